// `auvdx reproduce`: Table 2 of Herman (2024) beside the paper, figures like Figures 2–7 and
// an HTML report, from the bundled data. Flags are checked, the inputs planned, then the
// output directory is locked, the runs made and the set written as a whole.
#include <array>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/studies/commands.hpp"
#include "auvdx/studies/common/checks.hpp"
#include "auvdx/studies/common/flags.hpp"
#include "auvdx/studies/common/shared_options.hpp"
#include "auvdx/studies/output_set.hpp"
#include "auvdx/studies/reproduce.hpp"
#include "auvdx/studies/store.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;

namespace {

struct ReproduceCliOptions {
  std::string out = "out/reproduce";
  std::string data;
  std::string cases;
  std::string readme_assets;
  int jobs = 0;
  long max_points = -1;
  bool no_figures = false;
  std::optional<double> nominal_error, nominal_sign, bound_W;
  std::optional<std::string> nominal_seed;
  bool anti_windup = false, replace = false;
  std::vector<double> limits;
  std::vector<std::string> sets;
};

std::vector<std::string> case_ids(const std::string& list) {
  std::vector<std::string> out;
  for (const std::string& item : split(list, ',')) {
    const auto b = item.find_first_not_of(" \t");
    const auto e = item.find_last_not_of(" \t");
    if (b != std::string::npos) out.push_back(item.substr(b, e - b + 1));
  }
  if (!list.empty() && out.empty())
    throw InputError("--cases", "cases", "empty list; allowed: comma-separated case ids");
  return out;
}

/// The library options from the flags; InputError naming the flag for a bad value.
ReproduceOptions to_options(const ReproduceCliOptions& o, const CliContext& ctx) {
  ReproduceOptions ro;
  ro.data_dir = o.data.empty() ? data_dir() : o.data;
  ro.case_ids = case_ids(o.cases);
  ro.exec = ctx.execution(o.jobs, o.out);
  ro.exec.max_points = o.max_points;
  ro.exec.show_progress = ctx.writer();
  ro.reading.nominal_error_W = o.nominal_error;
  ro.reading.nominal_sign = o.nominal_sign;
  ro.reading.bound_W = o.bound_W;
  if (o.nominal_seed) {
    ro.reading.nominal_random_seed = parse_seed("--nominal-seed", "nominal-seed", *o.nominal_seed);
  }
  ro.reading.anti_windup = o.anti_windup;
  ro.reading.params.add_set_flags(o.sets);
  if (!o.limits.empty()) {
    if (o.limits.size() != 3) {
      throw InputError("--limits", "limits",
                       "expected three values; allowed: TAU_U_N,TAU_Q_NM,TAU_R_NM");
    }
    ro.reading.limits = std::array<double, 3>{o.limits[0], o.limits[1], o.limits[2]};
  }
  ro.reading.validate();
  ro.keep_series = !o.no_figures;
  return ro;
}

void report_written(const ReproduceCliOptions& o, const Reproduction& r) {
  std::cout << table2_text(r);
  if (!r.figures_note.empty() && !o.no_figures) {
    std::cerr << "auvdx reproduce: figures " << r.figures_note
              << "; table2.csv, table2.md and report.html were written without them\n";
  }
  std::cout << "wrote " << o.out << "/table2.csv, " << o.out << "/table2.md, " << o.out
            << "/report.html";
  std::size_t nfig = 0;
  for (const auto& kv : r.figures) nfig += kv.second.size();
  if (nfig) std::cout << " and " << nfig << " figures (SVG + PNG) in " << o.out << "/figures";
  std::cout << "\n";
}

void readme_assets(const ReproduceCliOptions& o, const Reproduction& r, OutputSet& assets) {
  const auto files = copy_readme_assets(r, o.out, assets);
  std::cout << "README assets:";
  for (const auto& f : files) std::cout << " " << f;
  std::cout << "\n";
  if (files.size() < 3) {
    std::cerr << "auvdx reproduce: the README figure (" << kReadmeFigureCase << " "
              << kReadmeFigureKey << ") was not rendered; only table2.md was copied\n";
  }
}

// Under mpirun every process plans and runs the study (collective); only the writer locks,
// writes and prints.
int run_reproduce_cmd(const ReproduceCliOptions& o, const CliContext& ctx) {
  std::error_code ec;
  if (!o.readme_assets.empty() &&
      fs::weakly_canonical(o.readme_assets, ec) == fs::weakly_canonical(o.out, ec)) {
    throw InputError(
        "--readme-assets", "readme-assets",
        "'" + o.readme_assets + "' is the --out directory; allowed: another directory");
  }
  const ReproduceOptions ro = to_options(o, ctx);
  ReproductionPlan plan;
  plan_reproduction(ro, plan);
  std::optional<OutputSet> assets, set;
  if (ctx.writer() && !o.readme_assets.empty()) {
    // The README assets are a set of their own: a file there auvdx did not write is refused
    // before anything runs.
    assets.emplace(o.readme_assets, "auvdx reproduce", std::vector<std::string>{}, kReadmeAssetsSet,
                   o.replace);
    for (const std::string& name : readme_asset_names()) assets->claim(name);
  }
  if (ctx.writer()) set.emplace(o.out, "auvdx reproduce", store_files(), "", o.replace);
  Reproduction r = run_reproduction(plan, ro);
  const StoredOutcome& out = r.outcome;
  if (!out.complete) {
    if (ctx.writer())
      std::cerr << "auvdx reproduce: stopped "
                << (out.stopped ? "by a signal" : "after --max-points") << " with "
                << (out.resumed + out.computed) << " of " << out.total << " runs stored in "
                << store_path(o.out) << "; run the same command again to resume\n";
    return 1;
  }
  if (!ctx.writer()) return 0;
  stage_reproduction(r, *set, !o.no_figures, o.jobs);
  set->commit();
  report_written(o, r);
  if (assets) readme_assets(o, r, *assets);
  return 0;
}

const char* const kFooter =
    "Runs the five Table 2 cases (data/paper/table2.yaml) twice each, with the actuator limits\n"
    "on (as the paper states them) and off, in parallel; prints every index beside the\n"
    "paper's value and writes DIR/table2.csv (case,limits,index,paper,auvdx,ratio),\n"
    "DIR/table2.md, DIR/figures/CASE/*.svg|png (like the paper's Figures 2-7, limits on solid,\n"
    "off dashed) and DIR/report.html with a verdict per case computed from the numbers.\n"
    "The files of DIR are replaced as one set (an interrupted run leaves the previous set).\n"
    "Resumable: each finished run (its indices and time series) is committed to\n"
    "DIR/store.sqlite; after Ctrl-C (or a kill, or --max-points) run the same command again:\n"
    "only the missing runs are computed, and the files are those of an uninterrupted run.\n"
    "Other inputs on the same DIR (cases, scenarios, gains, reading switches, --set,\n"
    "--limits, --no-figures) are refused, naming what differs: each reading its own --out DIR.\n"
    "Without gnuplot the tables and the HTML are still written (without figures).\n"
    "MPI: under mpirun every rank runs cases and rank 0 writes (the bytes of one process).\n\n"
    "Examples:\n"
    "  auvdx reproduce\n"
    "  auvdx reproduce --out out/repro --jobs 2\n"
    "  auvdx reproduce --out out/repro-part --max-points 4   (stops; the same command resumes)\n"
    "  auvdx reproduce --cases qv-linear,cl-linear --no-figures --out out/repro-linear\n"
    "  auvdx reproduce --readme-assets studies/results\n"
    "  auvdx reproduce --nominal-error 0 --no-figures --out out/repro-w0\n"
    "  auvdx reproduce --limits 1400,1768,1e6 --no-figures --out out/repro-no-yaw-limit\n"
    "  mpirun -np 2 auvdx reproduce --no-figures --out out/repro-mpi   (the same bytes)\n\n"
    "The reading switches change how the paper is read for every case, so one can measure\n"
    "what moves in table2.csv; outputs then say which reading was used.";

}  // namespace

void register_reproduce(CLI::App& app, CliContext& ctx) {
  auto opt = std::make_shared<ReproduceCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "reproduce", "Reproduce Table 2 of the paper beside its values, with figures and a report");
  sub->footer(kFooter);
  sub->add_option("--out", opt->out, "Output directory")->capture_default_str();
  add_jobs_option(sub, opt->jobs);
  sub->add_option("--cases", opt->cases,
                  "Comma-separated case ids (default: all): qv-linear, qv-complex-1, "
                  "qv-complex-2, cl-linear, cl-complex-1");
  sub->add_option("--data", opt->data,
                  "Data directory holding paper/table2.yaml (default: bundled)")
      ->check(CLI::ExistingDirectory);
  sub->add_option("--readme-assets", opt->readme_assets,
                  "Also copy table2.md and the README figure (complex trajectory (1), plan view, "
                  "limits on vs off) into this directory, as a set of their own that replaces "
                  "only files it wrote there");
  sub->add_flag("--no-figures", opt->no_figures, "Do not render figures");
  sub->add_option("--nominal-error", opt->nominal_error,
                  "Reading switch: nominal-model error W (default: the scenarios', 0.2); also "
                  "scales the bounds p~ = W|p^| of the robust term");
  sub->add_option("--nominal-sign", opt->nominal_sign,
                  "Reading switch: p^ = (1 + sign W) p with sign 1 or -1 (default: 1)");
  sub->add_option(
      "--bound-W", opt->bound_W,
      "Reading switch: robust-term bounds p~ = W_b |p^| in Pi_i only (default: W_b = W)");
  sub->add_option("--nominal-seed", opt->nominal_seed,
                  "Reading switch: random per-parameter errors p^ = (1 + W s_i) p with this seed "
                  "(an integer >= 0)");
  sub->add_flag("--anti-windup", opt->anti_windup,
                "Reading switch: freeze the integral and adaptive states of a saturated channel");
  sub->add_option(
         "--limits", opt->limits,
         "Reading switch: actuator limits TAU_U_N,TAU_Q_NM,TAU_R_NM for the limits-on runs")
      ->delimiter(',')
      ->expected(3);
  add_set_option(sub, opt->sets);
  integer_flag<long>(sub->add_option("--max-points", opt->max_points,
                                     "Stop after N newly computed runs (for testing interruption)"),
                     0)
      ->check(CLI::Range(0L, 1000000000L));
  add_replace_option(sub, opt->replace);
  sub->callback([opt, &ctx] { ctx.exit_code = run_reproduce_cmd(*opt, ctx); });
}

}  // namespace auvdx::studies
