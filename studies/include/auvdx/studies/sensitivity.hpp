#pragma once
/// \file sensitivity.hpp
/// `auvdx sensitivity`: which parameters drive the indices of a run.
///
///  - morris: Morris (1991) elementary effects over the factors of an uncertainty file (r
///    trajectories on a p-level grid of the unit cube, mapped through each distribution's
///    inverse CDF; bounded distributions only, since the grid reaches 0 and 1): μ, μ*
///    (Campolongo et al. 2007) and σ per factor, index and controller, with bootstrap
///    intervals over the trajectories, and the μ*–σ plot.
///  - sobol: first-order (Saltelli et al. 2010) and total (Jansen 1999) Sobol indices from a
///    Saltelli design of N base rows (random or scrambled Sobol base points), optional second
///    order, bootstrap intervals over the base rows, bar charts, and the estimates on the
///    prefixes N/8, N/4, N/2, N of the design (each a valid design) to show convergence.
///  - local: exact derivatives and elasticities ∂ln(index)/∂ln(p) of every smooth index with
///    respect to gains and the CG at the run's point (tuning/local.hpp, one Jet run per
///    controller); with a CG grid, ∂index/∂x_g and ∂index/∂z_g at every grid point (exact),
///    as a table and heat maps that `auvdx report SWEEP --derivatives DIR` places beside a
///    sweep's maps.
///
/// Every evaluation is a point of one Study run by the study engine (engine.hpp), so results
/// are identical for any thread or rank count; a controller and a design row make a point,
/// and every controller sees the same rows (common random numbers).
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "auvdx/core/controller.hpp"
#include "auvdx/core/engine.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/studies/store.hpp"
#include "auvdx/studies/study.hpp"
#include "auvdx/studies/sweep.hpp"
#include "auvdx/tuning/estimators.hpp"
#include "auvdx/tuning/local.hpp"
#include "auvdx/tuning/sampling.hpp"

namespace auvdx::studies {

enum class SensMethod { kMorris, kSobol, kLocal };
inline constexpr EnumNames<SensMethod, 3> kSensMethodNames{{{{SensMethod::kMorris, "morris"},
                                                             {SensMethod::kSobol, "sobol"},
                                                             {SensMethod::kLocal, "local"}}}};

/// Everything that defines a sensitivity study's results.
struct SensitivityConfig {
  SensMethod method = SensMethod::kLocal;
  std::string scenario_file;
  std::string vehicle_file;              ///< "" = the scenario's
  std::vector<std::string> gains_files;  ///< "" = the scenario's; one for all or one per controller
  std::vector<ControllerKind> controllers{ControllerKind::kQV, ControllerKind::kCL};
  /// --set, --duration, --no-limits: set on the base runs before the design.
  ParamSettings run_params;
  std::vector<std::string> indices{"RMS_e_L"};  ///< indices analysed (figures, tables)
  // morris and sobol
  std::string uncertainty_file;
  std::size_t trajectories = 10;  ///< Morris r
  int levels = 4;                 ///< Morris p
  std::size_t samples = 256;      ///< Sobol base rows N
  tuning::SampleMethod sampling = tuning::SampleMethod::kSobol;
  bool second_order = false;
  std::uint64_t seed = 1;
  std::size_t resamples = 1000;  ///< bootstrap resamples
  // local
  std::vector<std::string> params;  ///< empty: the 15 gains (grid mode: x_g, z_g)
  std::vector<Axis> grid;           ///< x_g and/or z_g axes (grid mode when non-empty)
  /// The design's memory limit in bytes (0: a quarter of RAM); a larger design is refused.
  std::size_t memory_limit = 0;
};

/// The Morris elementary effects of one controller and index, per factor.
struct MorrisResult {
  std::string controller, index;
  std::vector<tuning::MorrisEffects> effects;
};

/// The Sobol indices of one controller and index, and the same estimates on the prefixes
/// N/8, N/4, N/2, N of the design (each a valid design) with their number of base rows.
struct SobolResult {
  std::string controller, index;
  tuning::SobolIndices indices;
  std::vector<std::pair<std::size_t, tuning::SobolIndices>> convergence;
};

/// One point of a CG grid of exact derivatives (local --grid) under one controller.
struct DerivativePoint {
  RunStatus status = RunStatus::kOk;
  double diverged_at_s = 0;
  std::string reason;
  std::vector<double> values;  ///< per analysed index: value, ∂/∂x_g, ∂/∂z_g
};

/// The store codec of a grid point: encode through RecordWriter; decode checks every field
/// (RecordReader): an infeasible point has no values, any other three per analysed index
/// (`indices` of them). InputError("store record", …) otherwise.
std::string encode_derivative_point(const DerivativePoint& g);
DerivativePoint decode_derivative_point(const std::string& text, std::size_t indices);

/// What a sensitivity study computed: how the run went and, when complete, every estimate the
/// study's files hold.
struct SensitivityResult {
  bool complete = false;
  bool sharded = false;     ///< a --shard run: its share is stored, nothing else written
  std::string notice;       ///< the shard notice of a sharded run
  std::size_t runs = 0;     ///< closed-loop runs computed by this call (Jet runs for local)
  std::size_t resumed = 0;  ///< runs found in the store
  std::size_t diverged = 0;
  double wall_s = 0;
  std::vector<std::string> files;        ///< written (empty when not the writer or stopped)
  std::vector<std::string> reading;      ///< the plain-language reading of the report
  std::vector<std::string> controllers;  ///< "qv", "cl" (cfg.controllers order)
  // morris and sobol
  std::vector<std::string> factors;  ///< the uncertainty file's factors
  /// The design's runs, point = design row · controllers + controller.
  std::vector<RunOutcome> points;
  double morris_delta = 0;           ///< the Morris step (unit cube)
  std::vector<MorrisResult> morris;  ///< per controller, then index (cfg.indices order)
  std::vector<SobolResult> sobol;    ///< idem
  // local without a grid
  std::vector<tuning::LocalSensitivity> local;  ///< per controller
  // local with a grid
  std::vector<Axis> grid_axes;  ///< x_g, z_g
  /// point = grid point · controllers + controller (grid point in sweep.hpp's layout).
  std::vector<DerivativePoint> grid;
};

/// Parses --grid NAME=a:b:n for x_g or z_g (each once).
Axis parse_grid_axis(const std::string& arg, const std::vector<Axis>& earlier);

/// Checks the configuration (every refusal an InputError naming the flag or file and key) and
/// runs the study. Morris, Sobol, local and grid studies commit every run into
/// exec.store_dir's store.sqlite (store.hpp): an interrupted study resumes, exec.shard
/// evaluates a share of the runs into its own DIR (no outputs) for `auvdx merge`. The writer
/// writes the output set into that directory (`replace`: another command's set there may be
/// replaced); with no store directory nothing is read or written and the result holds every
/// estimate.
SensitivityResult run_sensitivity(const SensitivityConfig& cfg, const ExecutionOptions& exec,
                                  bool replace = false);

}  // namespace auvdx::studies
