// The controller flags shared by the study commands (--controllers, --gains) and the base run
// of each controller.
#include "auvdx/studies/common/controllers.hpp"

#include <algorithm>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/studies/common/checks.hpp"

namespace auvdx::studies {

std::vector<ControllerKind> parse_controllers(const std::string& list) {
  std::vector<ControllerKind> out;
  for (const std::string& name : split(list, ',')) {
    const std::vector<std::string> known = kControllerNames.names();
    if (std::find(known.begin(), known.end(), name) == known.end())
      throw InputError("--controllers", "controllers",
                       "'" + name + "' is not allowed; allowed: qv, cl");
    const ControllerKind k = kControllerNames.parse(name, "--controllers", "controllers");
    if (k == ControllerKind::kOpenLoop)
      throw InputError("--controllers", name,
                       "an open loop has no gains to study; allowed: qv, cl");
    if (std::find(out.begin(), out.end(), k) != out.end())
      throw InputError("--controllers", name,
                       "'" + name + "' given twice in '" + list + "'; allowed: each once");
    out.push_back(k);
  }
  return out;
}

std::vector<std::string> parse_gains(const std::vector<std::string>& args,
                                     const std::vector<ControllerKind>& controllers) {
  if (args.empty()) return {};
  if (args.size() == 1 && args[0].find('=') == std::string::npos) return args;
  std::vector<std::string> names;
  for (ControllerKind k : controllers) names.emplace_back(kControllerNames.name(k));
  std::vector<std::string> files(controllers.size());
  std::vector<char> given(controllers.size(), 0);
  for (const std::string& g : args) {
    const std::size_t eq = g.find('=');
    if (eq == std::string::npos)
      throw InputError(
          "--gains", "gains",
          "'" + g + "': with several --gains give each as CONTROLLER=FILE (qv=…, cl=…)");
    const std::string name = g.substr(0, eq);
    const ControllerKind k = kControllerNames.parse(name, "--gains", "controller");
    const auto it = std::find(controllers.begin(), controllers.end(), k);
    if (it == controllers.end())
      throw InputError(
          "--gains", name,
          "controller not in --controllers " + join(names, ",") + "; allowed: one of them");
    const std::size_t c = static_cast<std::size_t>(it - controllers.begin());
    if (given[c])
      throw InputError("--gains", name,
                       "gains given twice for " + name + "; allowed: one --gains per controller");
    given[c] = 1;
    files[c] = g.substr(eq + 1);
    if (files[c].empty())
      throw InputError("--gains", name, "no file after '='; allowed: CONTROLLER=FILE");
  }
  return files;
}

std::vector<RunSpec> base_runs(const ScenarioFile& file,
                               const std::vector<ControllerKind>& controllers,
                               const std::vector<std::string>& gains_files,
                               const RunOverrides& common, const ParamSettings& settings) {
  if (controllers.empty())
    throw InputError("--controllers", "controllers", "no controller given; allowed: qv, cl");
  if (gains_files.size() > 1 && gains_files.size() != controllers.size())
    throw InputError("--gains", "gains",
                     std::to_string(gains_files.size()) + " gains files for " +
                         std::to_string(controllers.size()) +
                         " controllers; allowed: one file for all controllers or one per "
                         "controller");
  std::vector<RunSpec> runs;
  for (std::size_t c = 0; c < controllers.size(); ++c) {
    RunOverrides ov = common;
    ov.controller = controllers[c];
    if (!gains_files.empty()) ov.gains_file = gains_files[gains_files.size() == 1 ? 0 : c];
    runs.push_back(make_checked_run(file, ov, settings));
  }
  return runs;
}

}  // namespace auvdx::studies
