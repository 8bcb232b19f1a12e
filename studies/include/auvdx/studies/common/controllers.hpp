#pragma once
/// \file controllers.hpp
/// The controller flags every study command shares: `--controllers qv,cl`, `--gains FILE` or
/// `--gains CONTROLLER=FILE`, and the base run of each controller built from them. One parser
/// and one set of messages for sweep, montecarlo and sensitivity.
#include <string>
#include <vector>

#include "auvdx/core/controller.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/run.hpp"
#include "auvdx/studies/common/settings.hpp"

namespace auvdx::studies {

/// Parses a comma-separated --controllers list of closed-loop controllers (qv, cl), each once.
/// An unknown name, an open loop (no gains to study) or a name given twice is an
/// InputError("--controllers", …) naming the controller.
std::vector<ControllerKind> parse_controllers(const std::string& list);

/// Parses --gains: no argument → {} (every controller keeps the scenario's gains); one FILE
/// without '=' → {FILE} (every controller); otherwise each CONTROLLER=FILE at most once, for a
/// controller of `controllers` → one entry per controller ("" = the scenario's gains).
std::vector<std::string> parse_gains(const std::vector<std::string>& args,
                                     const std::vector<ControllerKind>& controllers);

/// The base run of each controller: `common` (vehicle file) with the controller and its gains
/// file (`gains_files` as parse_gains returns it) applied to `file`, every string that reaches
/// an output checked as UTF-8, then the parameters `settings` sets (make_checked_run). Refuses
/// an empty controller list and a gains list that is neither empty, one file, nor one per
/// controller.
std::vector<RunSpec> base_runs(const ScenarioFile& file,
                               const std::vector<ControllerKind>& controllers,
                               const std::vector<std::string>& gains_files,
                               const RunOverrides& common, const ParamSettings& settings);

}  // namespace auvdx::studies
