#pragma once
/// \file sweep.hpp
/// Coupling sweeps: a grid over the CG offset (x_g, z_g) and any other vehicle or scenario
/// parameter by name, one closed-loop run per grid point and controller (QV, CL), run in
/// parallel with TBB, checkpointed so that an interrupted sweep resumes where it stopped, and
/// summarised per controller as a performance envelope.
///
/// Grid. Axis k has values v_k[0..n_k−1]; a point p has coordinates (c_0, …, c_{K−1}) in
/// mixed radix with the LAST axis fastest: p = ((c_0 n_1 + c_1) n_2 + c_2)…; axis 0 is x_g,
/// axis 1 is z_g, then the --param axes in the order given. A row is (point, controller):
/// row = p · (number of controllers) + controller position; sweep.csv is written in row order.
///
/// Envelope (per controller). The set E of grid points whose run has status ok and meets
/// every requirement (requirement.hpp). Its fraction is |E| / (number of grid points).
/// Its boundary ∂E is the set of points in E that have at least one grid neighbour — one
/// step (±1) along any axis, points outside the grid do not count — that is not in E. So the
/// boundary marks where, inside the swept region, the requirements stop being met.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "auvdx/core/binding.hpp"
#include "auvdx/core/controller.hpp"
#include "auvdx/core/engine.hpp"
#include "auvdx/core/gains.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/studies/common/settings.hpp"
#include "auvdx/studies/store.hpp"
#include "auvdx/studies/study.hpp"

namespace auvdx::tuning {
struct SearchSpace;
}

namespace auvdx::studies {

/// Parses a finite number (the whole text, strtod syntax); nullopt for anything else,
/// including "nan" and "inf".
std::optional<double> parse_finite(const std::string& text);

/// Parses a range "a:b:n" into n evenly spaced values a, a + (b−a)/(n−1), …, b (both ends
/// exact), or a single value "a". n must be an integer ≥ 1; n = 1 needs a = b; a, b finite.
/// Errors are InputError(flag, name, problem) with the spec and the allowed form in the
/// problem (e.g. flag "--xg", name "x_g").
std::vector<double> parse_range(const std::string& spec, const std::string& flag,
                                const std::string& name);

/// Resolves a sweep axis name through the core binding (binding.hpp); the CG is swept with
/// --xg/--zg, so naming x_g, z_g (or their vehicle keys) in --param is refused.
Parameter bind_param(const std::string& name);

/// One grid axis: a bound parameter and its values (each checked against the range).
struct Axis {
  Parameter param;
  std::string spec;  ///< as given, e.g. "-0.3:0.3:21"
  std::vector<double> values;
};

/// Parses "NAME=a:b:n" (a --param argument) into a checked axis.
Axis parse_param_axis(const std::string& arg);
/// Builds the x_g or z_g axis from a range spec (name "x_g" or "z_g").
Axis make_cg_axis(const std::string& name, const std::string& spec);

/// Grid geometry: sizes of each axis and point ↔ coordinates.
std::vector<std::size_t> grid_dims(const std::vector<Axis>& axes);
/// Number of points; SIZE_MAX when the product does not fit in std::size_t.
std::size_t grid_size(const std::vector<std::size_t>& dims);
std::vector<std::size_t> point_coords(const std::vector<std::size_t>& dims, std::size_t point);
std::size_t point_index(const std::vector<std::size_t>& dims,
                        const std::vector<std::size_t>& coords);

/// Envelope of one controller (see the file comment).
struct Envelope {
  std::vector<char> inside;    ///< per grid point
  std::vector<char> boundary;  ///< per grid point, ⊆ inside
  std::size_t count = 0;
  double fraction = 0;
};

/// The envelope of a mask of points meeting the criterion, on a grid of `dims`.
Envelope compute_envelope(const std::vector<std::size_t>& dims, const std::vector<char>& meets);

/// The requirements of a sweep that sets none: RMS_e_L<=1.5.
Requirements default_sweep_requirements();
/// "RMS_e_L <= 1.2 and RMS_e_A < 0.2": the requirements in the envelope's definition.
std::string envelope_criterion(const Requirements& r);

/// Settings of --retune (used only when the tuning library is built in).
struct RetuneSettings {
  std::string space_file;
  long budget = 60;
  std::string method = "nlopt:LN_BOBYQA";
  std::uint64_t seed = 1;
};

/// True when this build can retune (the auvdx::tuning library was found at configure time).
bool retune_available();

/// Largest grid (runs = points × controllers) a sweep runs without an explicit --max-runs.
inline constexpr std::size_t kDefaultMaxRuns = 1000000;

/// Everything that defines a sweep's results (the checkpoint fingerprint covers all of it).
struct SweepConfig {
  std::string scenario_file;
  std::vector<std::string> gains_files;  ///< "" = scenario's; one per controller (or one for all)
  std::vector<ControllerKind> controllers{ControllerKind::kQV, ControllerKind::kCL};
  std::vector<Axis> axes;  ///< x_g, z_g, then the --param axes
  /// The envelope's: RMS_e_L<=1.5 unless the command line or the scenario sets others.
  Requirements requirements = default_sweep_requirements();
  ParamSettings run_params;  ///< --set, --no-limits: set on the base runs before the axes
  std::optional<RetuneSettings> retune;
  /// A grid of more runs is refused (InputError naming --max-runs); not part of the results.
  std::size_t max_runs = kDefaultMaxRuns;
  /// How closely each envelope interval's ends are located (--boundary-tol, m); unset: a
  /// tenth of the x_g spacing. Changes the outputs, not the grid's runs.
  std::optional<double> boundary_tol_m;
};

/// One end of an envelope interval along x_g.
struct IntervalEnd {
  enum Kind { kGridEdge, kBisected };
  double x_m = 0;  ///< the outermost x_g found to meet the requirements
  /// The width of the bracket left (the nearest x_g found to fail lies this far outside);
  /// 0 at the grid's edge, where the envelope may go on beyond the grid.
  double uncertainty_m = 0;
  Kind kind = kBisected;
};

/// A maximal run of x_g along one line of the grid (one controller, one value of every other
/// axis) where the requirements hold: between the grid's passing and failing neighbours each
/// end is bisected (runs at the midpoint) until its bracket is no wider than the tolerance. A
/// line with a failure between two passes has two intervals. Bisection finds one crossing per
/// bracket: a bracket that holds several (a pocket narrower than the grid spacing) reports one.
struct EnvelopeInterval {
  std::size_t controller = 0;  ///< cfg.controllers position
  std::vector<double> others;  ///< the value of each axis after x_g (z_g first)
  IntervalEnd lo, hi;
};

/// Where the nominal CG (the scenario's, or the vehicle's) sits against the envelope of one
/// controller, on the grid line whose z_g is nearest to its own.
struct NominalMargin {
  std::size_t controller = 0;
  double x_g_m = 0, z_g_m = 0;  ///< the nominal CG
  double line_z_g_m = 0;        ///< the z_g of the line it is measured on
  bool found = false;           ///< the line has an interval at all
  bool inside = false;          ///< the nominal x_g is in one
  /// Inside: the distance to the nearer end; outside: minus the distance to the nearest
  /// interval.
  double margin_m = 0;
  bool at_grid_edge = false;  ///< inside, and the nearer end is the grid's edge (a lower bound)
  EnvelopeInterval interval;  ///< the interval it lies in, or the nearest
};

/// What a sweep computed: how the run went, and when every row is there the rows (grid
/// order), each controller's envelope and its intervals along x_g.
struct SweepResult {
  StoredOutcome outcome;                    ///< of the shard (counts are runs)
  bool sharded = false;                     ///< a --shard run: complete or not, no outputs written
  std::vector<RunOutcome> rows;             ///< every row, in row order (empty unless complete)
  std::vector<Envelope> envelopes;          ///< per controller, cfg.controllers order (idem)
  std::vector<EnvelopeInterval> intervals;  ///< by controller, then grid line (idem)
  /// Per controller, when only x_g and z_g vary (idem).
  std::vector<NominalMargin> margins;
  /// Where the numbers mislead (idem): per controller, the ok runs saturated for more than
  /// half their duration, and a grid where no point could run, with the first reason.
  std::vector<std::string> warnings;
  double wall_s = 0;
  bool complete() const { return outcome.complete; }
};

/// The tolerance of the interval ends: SweepConfig::boundary_tol_m, else a tenth of the x_g
/// spacing (0 with one x_g value).
double boundary_tolerance(const SweepConfig& cfg);
/// The answer of a sweep in sentences, with units: per controller, the x_g interval where the
/// requirements hold on the nominal CG's z_g line and the nominal CG's margin to its ends.
std::vector<std::string> interval_sentences(const SweepConfig& cfg, const SweepResult& r);

/// The loaded inputs of a sweep: one base setup per controller (scenario, vehicle and gains
/// files loaded) and, with --retune, the search space (its free parameters must not include
/// x_g or z_g: the sweep sets the CG).
struct SweepInputs {
  ScenarioFile scenario;      ///< the scenario file as loaded
  std::vector<RunSpec> base;  ///< one per controller
  Binding binding;            ///< the axes' parameters, resolved once (axis order)
  std::shared_ptr<const tuning::SearchSpace> space;
};
SweepInputs load_inputs(const SweepConfig& cfg);

/// The run of row `row` before any retuning: its controller's base run with the grid point's
/// values bound (InputError: the point's vehicle cannot exist).
RunSpec sweep_row_setup(const SweepConfig& cfg, const SweepInputs& in, std::size_t row);

/// The engine study of the sweep's rows (row = point · controllers + controller): the shared
/// point evaluator (study.hpp) or, with --retune, each row tuned from the base gains and then
/// scored by the same run. Refers to `cfg` and `in`, which must outlive it.
Study<RunOutcome> sweep_study(const SweepConfig& cfg, const SweepInputs& in);

/// Rows per engine batch: study_batch_size(controllers) (core/batch.hpp), whole lane batches
/// of each controller, several per call (1 with --retune).
std::size_t batch_size(const SweepConfig& cfg);

/// Runs (or resumes) a sweep. With exec.store_dir = DIR it commits every finished row into
/// DIR/store.sqlite (its metadata hold the fingerprint of the resolved inputs; the runs table
/// has the columns grid_point, controller, each axis, status, diverged_at_s, reason, every
/// index and with --retune tune_start_cost, tune_final_cost, tune_evaluations,
/// tune_termination, tuned_<gain>); with no store directory it only computes. Returns the rows
/// and envelopes when every row is there. Writes no output file. Collective under MPI.
/// Throws InputError when DIR holds a different sweep (naming what differs) or the grid has
/// more than cfg.max_runs runs.
SweepResult evaluate_sweep(const SweepConfig& cfg, const ExecutionOptions& exec);

/// evaluate_sweep holding DIR = exec.store_dir's output set (a second process on DIR fails at
/// once, naming the holder's pid), and when every row is done writing DIR/sweep.csv,
/// DIR/summary.json and DIR/envelope-<controller>.csv as one output set (output_set.hpp;
/// `replace`: another command's set in DIR may be replaced). No store directory: as
/// evaluate_sweep.
SweepResult run_sweep(const SweepConfig& cfg, const ExecutionOptions& exec, bool replace = false);

/// sweep.csv text for complete results (rows in grid order, numbers as %.17g).
std::string sweep_csv(const SweepConfig& cfg, const std::vector<RunOutcome>& rows);

/// Number formatted with round-trip precision (%.17g).
std::string fmt_exact(double x);

/// The canonical fingerprint of a config (the `fingerprint` entry of DIR/store.sqlite's
/// metadata): the RESOLVED inputs of the sweep, not the flags that named them — per controller
/// its kind, the value of every gain, the nominal-model settings and anti-windup; the vehicle
/// (every parameter, CG, actuator limits and whether they are enforced); the scenario
/// (trajectory, disturbance, initial state, duration, step, divergence bounds, open-loop
/// table); every axis with its values; the requirements; the retune settings and the resolved
/// search space. A resume whose fingerprint differs is refused, naming each differing entry
/// (e.g. "fingerprint.controllers.cl.gains.k_x (was 0.2, now 0.3)").
std::string sweep_fingerprint_json(const SweepConfig& cfg);

}  // namespace auvdx::studies
