#pragma once
/// \file montecarlo.hpp
/// Monte Carlo robustness (`auvdx montecarlo`, and the report `tune` writes of tuned gains):
/// N draws of the uncertain parameters of an uncertainty file (tuning/uncertainty.hpp), each
/// run by every case (a controller with its gains) — common random numbers: every case sees
/// the same unit points, so the same draws of everything that is not its own.
///
/// Study. Points are (sample, case): point = sample · cases + case, evaluated through the one
/// study engine (Study<RunOutcome>), so the results are identical for any thread or rank count.
/// A point's run is the case's nominal run with UncertaintySpec::draw(nominal, unit row of the
/// sample) applied. A diverged run is a result (status "diverged" with its time); a draw whose
/// vehicle cannot exist (M not positive definite, CG outside the hull) is status "infeasible".
///
/// Failure. A run fails when it diverges or breaks any requirement (requirement.hpp); an
/// infeasible draw is neither a failure nor a success of the controller: it is counted apart
/// and left out of every estimate. P(failure) = failed / feasible draws, with its Wilson 95 %
/// interval. Index statistics (quantiles 5/25/50/75/95 %, mean, standard deviation, with their
/// intervals) are over the runs with status ok; paired differences case 0 − case k over the
/// draws where both are ok. All statistics come from tuning/estimators.hpp.
///
/// Outputs (one output set; stage_montecarlo_outputs stages them under a sub-directory):
///   samples.csv   one row per (sample, case): sample, case, every uncertain parameter's value,
///                 status, diverged_at_s, failed, every index of Indices::names(), reason;
///   summary.json  format "auvdx-montecarlo-1": settings, per case the counts, P(failure),
///                 per index the estimates and the rank correlations with each parameter, the
///                 paired differences, and the estimates at N = 2^k prefixes;
///   report.html   the verdict, tables, how the estimates settle as N grows, and figures
///                 (ECDF and histogram of the key indices per case, each key index against its
///                 most influential parameters by |Spearman ρ|), figures/*.png|svg.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "auvdx/core/controller.hpp"
#include "auvdx/core/engine.hpp"
#include "auvdx/core/run.hpp"
#include "auvdx/studies/output_set.hpp"
#include "auvdx/studies/simulate/memory.hpp"
#include "auvdx/studies/store.hpp"
#include "auvdx/studies/study.hpp"
#include "auvdx/studies/sweep.hpp"
#include "auvdx/tuning/estimators.hpp"
#include "auvdx/tuning/sampling.hpp"
#include "auvdx/tuning/uncertainty.hpp"

namespace auvdx::studies {

/// One system under study: a label (a column value of samples.csv and a key of summary.json,
/// e.g. "qv", "cl", "tuned") and its nominal run.
struct MonteCarloCase {
  std::string label;
  RunSpec nominal;
};

/// What is studied: the cases and the uncertain parameters (checked against every case).
struct MonteCarloInputs {
  std::vector<MonteCarloCase> cases;
  tuning::UncertaintySpec uncertainty;
};

/// Checks and assembles inputs: at least one case, distinct labels of letters, digits, '_',
/// '-' and '.' (they name CSV values, JSON keys and figure legends), and
/// uncertainty.check_nominal(case.nominal) for every case (an uncertainty file that does not
/// fit the vehicle is an InputError naming the file and the entry's key). `source` names the
/// cases in messages.
MonteCarloInputs make_montecarlo_inputs(std::vector<MonteCarloCase> cases,
                                        tuning::UncertaintySpec uncertainty,
                                        const std::string& source = "code");

/// The settings that define the results.
struct MonteCarloSettings {
  std::size_t samples = 1000;  ///< N ≥ 2 (sobol: a power of two)
  tuning::SampleMethod sampling = tuning::SampleMethod::kRandom;
  std::uint64_t seed = 1;  ///< the unit points and the bootstrap resamples
  /// What a run must meet besides not diverging: it fails when any is broken.
  Requirements requirements;
  double level = 0.95;           ///< confidence level of every interval
  std::size_t resamples = 1000;  ///< bootstrap resamples of the quantile and std intervals
};
/// InputError("--samples", "samples", …) for N < 2 or, with sobol, N not a power of two (the
/// balance of scrambled Sobol points holds only for 2^k points: refused, not warned); the
/// dimension against sobol_max_dimension() (InputError(file, "parameters", …)).
void check_montecarlo_settings(const MonteCarloSettings& s, const tuning::UncertaintySpec& u);

/// The memory a Monte Carlo study of `samples` draws of `dimension` parameters, each run by
/// `cases` cases, holds while it runs and writes (per run: its result, its draw's unit point
/// and its samples.csv row), as --samples sets it; check it with check_study_size (memory.hpp)
/// before anything is created.
StudySize montecarlo_size(std::size_t samples, std::size_t cases, std::size_t dimension);

/// The unit points of a study: unit_samples(sampling, samples, dimension, seed).
tuning::PointSet montecarlo_unit_points(const MonteCarloSettings& s,
                                        const tuning::UncertaintySpec& u);

/// The point of (sample, case).
inline std::size_t montecarlo_point(std::size_t sample, std::size_t c, std::size_t cases) {
  return sample * cases + c;
}

/// The engine study of (sample, case) points over `unit` (its rows are the samples). The
/// returned study refers to `in` and `unit`, which must outlive it. `encode`/`decode` are set
/// (one line of text per result), so process backends can move results.
Study<RunOutcome> montecarlo_study(const MonteCarloInputs& in, const tuning::PointSet& unit);

/// The fingerprint of what the stored results depend on (the store refuses a resume whose
/// fingerprint differs, naming the entry): per case its label, controller kind, the value of
/// every bindable parameter (gains, CG, vehicle fields, W, disturbance scale, duration,
/// nominal errors), the nominal-model rule, sign, seed, bound and CL model, anti-windup,
/// whether the limits are enforced, the step, initial state, trajectory and disturbance
/// signals and divergence bounds; the uncertain parameters and their distributions; N, the
/// sampling and the seed. Not the requirements, level or resamples: they change the outputs,
/// not the runs, so a resume may ask for others.
nlohmann::json montecarlo_fingerprint(const MonteCarloInputs& in, const MonteCarloSettings& s);

/// Points per evaluate_batch call: study_batch_size(cases) (core/batch.hpp), so consecutive
/// (sample, case) points fill whole lane batches of each case, several per call.
std::size_t montecarlo_batch(const MonteCarloInputs& in);

struct MonteCarloResult {
  tuning::PointSet unit;                        ///< samples × dimension unit points
  std::vector<std::optional<RunOutcome>> rows;  ///< by point; all set when outcome.complete
  EngineOutcome outcome;
  std::size_t dropped = 0;  ///< stored records that did not decode (computed again)
  double wall_s = 0;
};

/// Runs the study through the runner (study.hpp): with exec.store_dir it resumes from and
/// commits into that directory's store (collective under MPI), otherwise it only computes
/// (`resumed` may then hold results of an earlier run by point). Writes no output file. Every
/// process of a multi-process backend ends with every result.
MonteCarloResult run_montecarlo(const MonteCarloInputs& in, const MonteCarloSettings& s,
                                const ExecutionOptions& exec,
                                std::vector<std::optional<RunOutcome>> resumed = {});

/// The statistics of one index of one case.
struct IndexSummary {
  std::string name;
  std::size_t n = 0;                        ///< runs with status ok
  std::vector<tuning::Estimate> quantiles;  ///< at kMonteCarloQuantiles (empty when n < 2)
  tuning::Estimate mean, stddev;            ///< (n ≥ 2)
  std::vector<double> rank_correlation;     ///< Spearman ρ with each uncertain parameter
};
inline constexpr double kMonteCarloQuantiles[] = {0.05, 0.25, 0.5, 0.75, 0.95};

struct CaseSummary {
  std::string label;
  std::size_t ok = 0, diverged = 0, infeasible = 0, exceeded = 0, failed = 0;
  tuning::Estimate p_failure;         ///< failed / (ok + diverged), Wilson
  std::vector<IndexSummary> indices;  ///< Indices::names() order
};

/// case 0 − case k on the draws where both are ok, per index.
struct PairedSummary {
  std::string a, b;
  std::vector<tuning::PairedComparison> indices;  ///< Indices::names() order
  /// Draws where exactly one of the two fails (feasible for both): a fails alone, b alone.
  std::size_t only_a_failed = 0, only_b_failed = 0;
};

/// The estimates of the first n samples (n = 2, 4, 8, …, and N).
struct PrefixEstimate {
  std::size_t n = 0;
  std::vector<tuning::Estimate> p_failure;  ///< per case
  /// per case, per key index (montecarlo_key_indices()): the mean with its interval over the
  /// ok runs of the prefix (value NaN when fewer than 2).
  std::vector<std::vector<tuning::Estimate>> mean;
};

struct MonteCarloSummary {
  std::vector<std::string> parameters;  ///< the uncertain parameters' names
  std::vector<CaseSummary> cases;
  std::vector<PairedSummary> paired;  ///< case 0 against each other case
  std::vector<PrefixEstimate> settling;
};

/// The indices the report draws and follows as N grows: RMS_e_L, RMS_e_A, MIAC_tau_u,
/// MIAC_tau_q, MIAC_tau_r.
const std::vector<std::string>& montecarlo_key_indices();

/// The statistics of a complete result (every row set).
MonteCarloSummary summarize_montecarlo(const MonteCarloInputs& in, const MonteCarloSettings& s,
                                       const MonteCarloResult& r);

/// samples.csv text (see the file comment; numbers as %.17g).
std::string montecarlo_samples_csv(const MonteCarloInputs& in, const MonteCarloSettings& s,
                                   const MonteCarloResult& r);
/// summary.json.
nlohmann::json montecarlo_summary_json(const MonteCarloInputs& in, const MonteCarloSettings& s,
                                       const MonteCarloSummary& sum);
/// The plain-language verdict of the report (also printed by the command).
std::string montecarlo_verdict(const MonteCarloInputs& in, const MonteCarloSettings& s,
                               const MonteCarloSummary& sum);

/// Stages samples.csv, summary.json, report.html and the figures of a complete result into
/// `set` under `prefix` ("" for the top of the set, or a sub-directory such as "montecarlo":
/// files "montecarlo/samples.csv", …; the page links its figures relative to itself). The
/// caller commits. Without gnuplot the page says the figures were skipped. Returns the
/// summary it wrote (summarize_montecarlo), e.g. for the verdict on stdout.
MonteCarloSummary stage_montecarlo_outputs(OutputSet& set, const std::string& prefix,
                                           const MonteCarloInputs& in, const MonteCarloSettings& s,
                                           const MonteCarloResult& r);

/// The command's resolved flags.
struct MonteCarloConfig {
  std::string scenario_file, vehicle_file, uncertainty_file;
  std::vector<ControllerKind> controllers{ControllerKind::kQV, ControllerKind::kCL};
  std::vector<std::string>
      gains_files;           ///< empty: the scenario's; one for all or one per controller
  ParamSettings run_params;  ///< --set, --no-limits: set on the base runs before the draws
  MonteCarloSettings settings;
};
/// Loads the scenario (with the overrides), the gains of each controller and the uncertainty
/// file, and checks them (make_montecarlo_inputs, check_montecarlo_settings).
MonteCarloInputs load_montecarlo_inputs(const MonteCarloConfig& cfg);

}  // namespace auvdx::studies
