// `auvdx report DIR`: the coupling-sensitivity report of a finished sweep (heat maps over
// (x_g, z_g) for QV, CL and QV − CL, envelope boundaries, line plots for 1-D sweeps, a computed
// summary stating the actuator limits used), as one HTML page with SVG/PNG figures.
#include <iostream>
#include <memory>
#include <optional>

#include "auvdx/core/errors.hpp"
#include "auvdx/studies/commands.hpp"
#include "auvdx/studies/common/settings.hpp"
#include "auvdx/studies/common/shared_options.hpp"
#include "auvdx/studies/sweep_report.hpp"

namespace auvdx::studies {

namespace {

struct ReportCmdOptions {
  std::string dir, index, out, derivatives;
  RequireFlags require;
  bool replace = false;
};

/// The report's --threshold took a bare VALUE for --index (or the sweep's first requirement's
/// index): as a requirement, INDEX<=VALUE.
RequireFlags with_threshold_index(RequireFlags f, const std::string& index) {
  for (std::string& t : f.threshold)
    if (t.find_first_of("<>=") == std::string::npos) t = index + "<=" + t;
  return f;
}

void run_report(const ReportCmdOptions& o) {
  // Refuse bad requirements and a bad target before reading anything else.
  ReportOptions ro;
  ro.index = o.index;
  if (!o.require.require.empty()) ro.requirements = resolve_requirements(o.require, {}, std::cerr);
  if (!o.out.empty()) check_report_target(o.out, "--out");
  const SweepTable t = read_sweep(o.dir);
  if (!o.require.threshold.empty()) {
    const std::string index = report_index(t, ro);
    ro.requirements = resolve_requirements(with_threshold_index(o.require, index), {}, std::cerr);
  }
  ro.out_html = o.out;
  ro.derivatives_dir = o.derivatives;
  ro.replace = o.replace;
  const std::string index = report_index(t, ro);
  std::cout << limits_sentence(t.limits) << "\n";
  for (const std::string& s : t.answer) std::cout << s << "\n";
  for (const std::string& s : t.warnings) std::cout << "warning: " << s << "\n";
  for (const std::string& s : summary_sentences(t, index, report_requirements(t, ro)))
    std::cout << s << "\n";
  const std::string html = write_report(t, ro);
  std::cout << "wrote " << html << "\n";
}

}  // namespace

void register_report(CLI::App& app, CliContext&) {
  auto opt = std::make_shared<ReportCmdOptions>();
  CLI::App* sub = app.add_subcommand(
      "report", "Render the coupling-sensitivity report of a finished sweep (HTML + figures)");
  sub->footer(
      "Reads the runs of a finished sweep from DIR/store.sqlite (read-only) and the axes'\n"
      "units and actuator limits from DIR/summary.json (written by 'auvdx sweep --out DIR'),\n"
      "and writes DIR/report.html with heat maps of the index over the first two swept axes\n"
      "(x_g, z_g) for each controller and for QV − CL, diverged points as black crosses,\n"
      "infeasible CG points as grey squares and the envelope boundary as a line; a 1-D sweep\n"
      "gets line plots. The page states the actuator limits the runs used. The summary\n"
      "sentences are also printed.\n"
      "The envelope is where the sweep's requirements hold unless --require gives others; the\n"
      "index mapped is the first requirement's unless --index names another.\n"
      "--out must be a new file or a report auvdx wrote (never a device or another file).\n"
      "--derivatives SENS_DIR adds the exact maps of ∂index/∂x_g and ∂index/∂z_g written by\n"
      "'auvdx sensitivity --method local --grid x_g=… --grid z_g=…' on the same grid and\n"
      "controllers (refused otherwise).\n"
      "MPI: a report has nothing to distribute; under mpirun rank 0 writes it, the other ranks\n"
      "exit at once with 0 and print nothing.\n\n"
      "Examples:\n"
      "  auvdx report out/sweep-complex\n"
      "  auvdx report out/sweep-complex --index MIAC_tau_q\n"
      "  auvdx report out/sweep-complex --index RMS_e_A --require 'RMS_e_A<=0.2' --out "
      "out/rms-e-a.html\n"
      "  auvdx sensitivity --method local --scenario data/scenarios/qv-complex-1.yaml \\\n"
      "      --grid x_g=-0.3:0.3:21 --grid z_g=0:0.4:21 --out out/dmaps && \\\n"
      "    auvdx report out/sweep-complex --derivatives out/dmaps");
  sub->add_option("dir", opt->dir, "Sweep output directory")
      ->required()
      ->check(CLI::ExistingDirectory);
  sub->add_option("--index", opt->index,
                  "Index to map (a sweep.csv column, e.g. RMS_e_L, MIAC_tau_q; default: the "
                  "first requirement's index)");
  add_require_options(sub, opt->require, "the envelope drawn (default: the sweep's)");
  sub->get_option("--threshold")
      ->description("Deprecated: VALUE is --require 'INDEX<=VALUE' for --index")
      ->type_name("VALUE");
  sub->add_option("--out", opt->out, "HTML file (default DIR/report.html; figures beside it)");
  sub->add_option("--derivatives", opt->derivatives,
                  "Output directory of 'auvdx sensitivity --method local --grid' on the same "
                  "grid: its exact derivative maps are shown beside the heat maps")
      ->check(CLI::ExistingDirectory);
  add_replace_option(sub, opt->replace);
  sub->callback([opt] { run_report(*opt); });
}

}  // namespace auvdx::studies
