#pragma once
/// \file reproduce.hpp
/// Reproduction of Herman (2024), Table 2: the five cases run as the paper states them
/// (actuator limits on) and with the limits off, every index beside the paper's value, and
/// verdicts computed from the numbers. The pure parts (paper table, comparison rows, verdicts,
/// tables, HTML) work on plain structs so they can be checked on hand-made inputs.
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "auvdx/core/engine.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/core/run.hpp"
#include "auvdx/core/simulate.hpp"
#include "auvdx/studies/common/settings.hpp"
#include "auvdx/studies/figures.hpp"
#include "auvdx/studies/output_set.hpp"
#include "auvdx/studies/study.hpp"

namespace auvdx::studies {

/// The 21 indices of Table 2 in the paper's row order, as summary.json key names:
/// MIAE_*, mean_*, std_* of x_e, y_e, z_e, θ_e, ψ_e; MIAC_tau_u/q/r; RMS_e_L, RMS_e_A, mean_K.
const std::vector<std::string>& table2_index_names();

/// Display label of a Table 2 index with its unit, e.g. "MIAE y_e [m]".
std::string table2_index_label(const std::string& index);

/// One column of Table 2 (data/paper/table2.yaml).
struct PaperCase {
  std::string id;                        ///< e.g. "qv-linear"
  std::string label;                     ///< e.g. "QV, linear t."
  std::string scenario_file;             ///< resolved path of the scenario reproducing it
  std::map<std::string, double> values;  ///< every index of table2_index_names()
};

struct PaperTable {
  std::string source;
  std::string file;
  std::vector<PaperCase> cases;
  /// The case with this id, or nullptr.
  const PaperCase* find(const std::string& id) const;
};

/// Loads data/paper/table2.yaml with the one strict YAML reader; InputError (file, key, what
/// is allowed) on a missing case field, a missing or unknown index, a non-finite value, a
/// duplicate id, an id that cannot name a directory, text that is not UTF-8, or any other
/// malformed input. Scenario paths are resolved relative to the file's directory.
PaperTable load_paper_table(const std::string& path);
/// As load_paper_table, from text (`name` stands for the file in messages; relative scenario
/// paths are resolved against `base_dir`, kept as written when it is empty). Only ever throws
/// InputError (or std::bad_alloc): safe on any input, e.g. for fuzzing.
PaperTable parse_paper_table(const std::string& yaml_text, const std::string& name,
                             const std::string& base_dir = "");

/// What the comparison and the verdicts need from one run, as plain data.
struct RunSummary {
  bool diverged = false;
  double diverged_at_s = 0;
  std::string reason;
  double end_time_s = 0;
  std::map<std::string, double> indices;  ///< Indices::named(): Table 2 + saturated_s_* + peak_*
  std::vector<double> t_s, e_L_m;         ///< ‖e_L(t)‖ series (may be empty)
};

RunSummary summarize_run(const RunResult& r);

/// One case run both ways. The time series are kept only for figures (may be empty).
struct CaseResult {
  std::string id, label;
  RunSummary limits_on, limits_off;
  std::array<double, 3> limits{};  ///< of the limits-on run's vehicle: |τ_u| N, |τ_q|, |τ_r| N·m
  std::vector<Sample<double>> series_on, series_off;
};

/// One line of table2.csv.
struct ComparisonRow {
  std::string case_id;
  std::string limits;  ///< "on" | "off"
  std::string index;
  double paper = 0, auvdx = 0;
  double ratio = 0;  ///< auvdx / paper (NaN when paper = 0)
};

/// Rows in order case × limits (on, off) × index; every case of `results` must be in `paper`.
std::vector<ComparisonRow> comparison_rows(const PaperTable& paper,
                                           const std::vector<CaseResult>& results);

/// Thresholds of the verdicts; the HTML states them.
struct VerdictRules {
  /// An index "differs from the paper" when |auvdx − paper| > tolerance·|paper|.
  double tolerance = 0.25;
  /// The trajectory is lost with limits on when that run diverges, or when
  /// RMS‖e_L‖(limits on) > lost_rms_factor · RMS‖e_L‖(limits off).
  double lost_rms_factor = 3.0;
  /// Time it is lost: the divergence time, or the first t with
  /// ‖e_L(t)‖(limits on) > lost_error_factor · max_t ‖e_L(t)‖(limits off).
  double lost_error_factor = 2.0;
  /// Human-readable statement of the rules (for the HTML and MD).
  std::string describe() const;
};

struct Deviation {
  std::string index;
  double paper = 0, auvdx = 0, ratio = 0;
};

/// Whether |auvdx − paper| > tolerance·|paper| (and auvdx ≠ paper when paper = 0).
bool differs(double paper, double auvdx, double tolerance);

struct CaseVerdict {
  std::string id, label;
  std::string status_on, status_off;  ///< "ok" or "diverged at T s (reason)"
  std::array<double, 3> saturated_on_s{}, saturated_off_s{};
  bool lost_with_limits = false;
  std::optional<double> lost_at_s;  ///< when it was lost (if the series allows telling)
  std::string lost_because;         ///< which part of the rule fired
  std::vector<Deviation> deviations_on, deviations_off;
  int compared = 0;               ///< indices compared per setting
  bool within_tolerance = false;  ///< limits on: no index differs by more than the tolerance
  std::string text;               ///< the verdict paragraph (from the numbers above)
};

CaseVerdict case_verdict(const PaperCase& paper, const CaseResult& result,
                         const VerdictRules& rules = {});

/// A comparison the paper makes between QV and CL (§4.4): "QV's MIAE y_e below CL's on the
/// linear trajectory" etc. Evaluated on the auvdx numbers and on the paper's own.
struct Claim {
  std::string text;
  std::string qv_id, cl_id, index;
  std::string limits;  ///< "on" | "off"
  double qv = 0, cl = 0;
  bool holds = false;
  bool holds_in_paper = false;
};

/// The §4.4 claims that QV's MIAE y_e and z_e are below CL's on the linear and the complex (1)
/// trajectories, for both limit settings; a claim is skipped when one of its cases is absent.
std::vector<Claim> paper_claims(const PaperTable& paper, const std::vector<CaseResult>& results);

/// Everything one reproduction produced.
struct Reproduction {
  PaperTable paper;
  std::string reading;  ///< ReadingOverrides::describe() of the runs ("" = as the paper)
  VerdictRules rules;
  std::vector<CaseResult> cases;
  std::vector<ComparisonRow> rows;
  std::vector<CaseVerdict> verdicts;
  std::vector<Claim> claims;
  std::map<std::string, std::vector<FigureFile>> figures;  ///< case id → figures written
  std::string figures_note;                                ///< why figures are missing, if they are
  StoredOutcome outcome;  ///< runs stored, computed; incomplete: stopped, `cases` empty
};

/// table2.csv: header `case,limits,index,paper,auvdx,ratio`, one row per ComparisonRow.
std::string table2_csv(const std::vector<ComparisonRow>& rows);

/// table2.md: per case, paper | limits on | limits off | ratio on | ratio off for every index,
/// then the status lines.
std::string table2_markdown(const Reproduction& r);

/// The stdout table: rows = indices, per case columns paper, on, off, on/paper.
std::string table2_text(const Reproduction& r);

/// report.html: the table, the claims, a verdict per case and the figures; `figure_dir` is the
/// path of the figures relative to the HTML file. Only figures listed in r.figures are
/// referenced.
std::string report_html(const Reproduction& r, const std::string& figure_dir);

/// Fills rows, verdicts and claims from paper + cases.
void evaluate(Reproduction& r);

/// Switches of how the paper is read, to measure what moves when one changes.
/// Empty: the bundled scenarios as they are (the paper's case).
struct ReadingOverrides {
  std::optional<double> nominal_error_W;  ///< W in p̂ = (1 + sign·W)p and in p̃ = W|p̂| of Π_i
  std::optional<double> nominal_sign;     ///< +1 (p̂ = 1.2p) or −1 (p̂ = 0.8p), scale rule
  /// Robust-term bounds only: p̃ = W_b|p̂| in Π_i of (A40), (A51), (A61) with W_b in place of
  /// the nominal error W (the nominal model p̂ itself is unchanged).
  std::optional<double> bound_W;
  std::optional<std::uint64_t> nominal_random_seed;  ///< random rule p̂ = (1 + W s_i)p, seed
  bool anti_windup = false;                     ///< freeze ∫ζ_e and f̂ of a saturated channel
  std::optional<std::array<double, 3>> limits;  ///< |τ_u| N, |τ_q| N·m, |τ_r| N·m
  /// Parameters set on every run (--set), with the limits (set through the same Binding).
  ParamSettings params;
  bool any() const;
  /// e.g. "nominal W = 0; limits 1400 N, 1768 N·m, 1e+06 N·m"; "" when none.
  std::string describe() const;
  /// InputError (key = the CLI option) on W outside [0, 0.95], sign not ±1, a limit ≤ 0; a
  /// --set of limits_enforced (each case runs with the limits on and off) or of W with
  /// --nominal-error.
  void validate() const;
  /// `params` with the --limits values (the vehicle fields tau_u_N, tau_q_N_m, tau_r_N_m), each
  /// parameter once; the limits-on run of a case is its scenario's run with these set.
  ParamSettings run_params() const;
};

struct ReproduceOptions {
  ReadingOverrides reading;
  std::string data_dir;               ///< contains paper/table2.yaml
  std::vector<std::string> case_ids;  ///< empty: every case of the table
  bool keep_series = true;            ///< keep time series (for figures)
  /// How the runs are evaluated: with a store_dir each finished run is committed to
  /// DIR/store.sqlite and a rerun evaluates only the missing ones. With a backend over several
  /// processes (MPI) run_reproduction is collective and every process gets every result; only
  /// the writer process may write them.
  ExecutionOptions exec;
};

/// A run's result as one store record (RecordWriter, store.hpp), the time series included:
/// decode_run_result(encode_run_result(r)) equals r bit for bit. The same text is committed
/// to DIR/store.sqlite and sent between MPI processes.
std::string encode_run_result(const RunResult& r);
/// Reads what encode_run_result wrote, refusing (InputError("store record", key, …)) a record
/// longer than `max_bytes`, edited, of another version or with a field of the wrong type or
/// count. Never crashes on any text.
RunResult decode_run_result(const std::string& text, std::size_t max_bytes);
/// The longest record encode_run_result writes for a run of `spec` (its time series kept).
std::size_t run_record_bytes(const RunSpec& spec);

/// The fingerprint of a reproduction's runs (store.hpp): per run, in point order, its case,
/// scenario, vehicle and controller as resolved (scenario files, reading switches, --set and
/// --limits applied), and whether the time series are kept.
nlohmann::json reproduce_fingerprint(const std::vector<const PaperCase*>& cases,
                                     const std::vector<RunSpec>& runs, bool keep_series);

/// The checked inputs of a reproduction: the paper's table, the selected cases and their
/// runs (two per case: limits on, then limits off), built before anything runs or is written.
struct ReproductionPlan {
  PaperTable paper;
  std::vector<const PaperCase*> cases;  ///< into `paper` (the plan is not copied)
  std::vector<RunSpec> runs;
  std::string reading;
  ReproductionPlan() = default;
  ReproductionPlan(const ReproductionPlan&) = delete;
  ReproductionPlan& operator=(const ReproductionPlan&) = delete;
};

/// Validates the options (InputError naming the flag), loads the table and the scenarios
/// (InputError on an unknown case id or a bad file) and builds the runs.
void plan_reproduction(const ReproduceOptions& o, ReproductionPlan& plan);

/// Runs every run of the plan as one study on the engine; results are stored by index, so
/// the output is identical for any thread count. When stopped (a signal, max_points) before
/// every run is done, returns only the outcome (nothing to write).
Reproduction run_reproduction(const ReproductionPlan& plan, const ReproduceOptions& o);
/// plan_reproduction + run_reproduction.
Reproduction run_reproduction(const ReproduceOptions& o);

/// Stages table2.csv, table2.md, figures/CASE/*.svg|png (rendered into the staging area when
/// gnuplot is available and `figures`) and report.html into `set`. Fills r.figures and
/// r.figures_note. The caller commits.
void stage_reproduction(Reproduction& r, OutputSet& set, bool figures, int jobs);

/// One output set in `out_dir` (stage_reproduction, then commit). Returns the files written.
std::vector<std::string> write_reproduction(Reproduction& r, const std::string& out_dir,
                                            bool figures, int jobs);

/// The figure copied for the README: the plan view of this case, limits on vs off.
inline constexpr const char* kReadmeFigureCase = "qv-complex-1";
inline constexpr const char* kReadmeFigureKey = "plan";

/// The README assets are an output set of their own in their directory (this set name, the
/// command "auvdx reproduce"): a file there that its manifest does not list is never
/// replaced (unless --replace).
inline constexpr const char* kReadmeAssetsSet = "readme-assets";

/// The names of the README assets: table2.md and the README figure (SVG + PNG).
std::vector<std::string> readme_asset_names();

/// Copies table2.md and the README figure (SVG + PNG) from `out_dir` into `assets` (the
/// OutputSet of set kReadmeAssetsSet) and commits it. Returns the files written.
std::vector<std::string> copy_readme_assets(const Reproduction& r, const std::string& out_dir,
                                            OutputSet& assets);

}  // namespace auvdx::studies
