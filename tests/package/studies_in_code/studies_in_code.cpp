// Three studies run from code against the installed package, with no store directory (the
// bundled data files are read, nothing is written): a sweep over a CG grid, a Monte Carlo of
// 8 draws and a Sobol study of one controller, each printing numbers of its typed result.
// Usage: studies_in_code DATA_DIR
#include <algorithm>
#include <auvdx/auvdx.hpp>
#include <auvdx/studies/montecarlo.hpp>
#include <auvdx/studies/sensitivity.hpp>
#include <auvdx/studies/study.hpp>
#include <auvdx/studies/sweep.hpp>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

namespace {

using namespace auvdx;
using namespace auvdx::studies;

ExecutionOptions in_memory() {
  ExecutionOptions exec;  // store_dir "": nothing is read or written
  exec.show_progress = false;
  return exec;
}

int sweep(const std::string& data) {
  SweepConfig cfg;
  cfg.scenario_file = data + "/scenarios/qv-linear.yaml";
  cfg.run_params.add("--duration", "duration_s", 20.0);
  cfg.axes = {make_cg_axis("x_g", "-0.1:0.1:3"), make_cg_axis("z_g", "0:0.3:2")};
  cfg.requirements = parse_requirements({"RMS_e_L<=3.0"}, "code", "requirements");
  const SweepResult r = evaluate_sweep(cfg, in_memory());
  if (!r.complete()) return 1;
  const std::size_t points = grid_size(grid_dims(cfg.axes));
  const std::size_t nc = cfg.controllers.size();
  std::printf("sweep: %zu points, %zu controllers, %zu rows\n", points, nc, r.rows.size());
  const Requirement& req = cfg.requirements.all.front();
  const std::size_t pos = index_position(req.index);
  for (std::size_t c = 0; c < nc; ++c) {
    std::size_t meets = 0;
    for (std::size_t p = 0; p < points; ++p) {
      const RunOutcome& row = r.rows[p * nc + c];
      meets += row.status == RunStatus::kOk && row.indices[pos] <= req.value ? 1 : 0;
    }
    std::size_t boundary = 0;
    for (const char b : r.envelopes[c].boundary) boundary += b ? 1 : 0;
    std::printf("sweep envelope %s: count %zu, rows meeting %zu, boundary %zu\n",
                to_string(cfg.controllers[c]), r.envelopes[c].count, meets, boundary);
  }
  const RunOutcome& last = r.rows.back();
  std::printf("sweep row %zu: status %s, %s = %.6f m\n", r.rows.size() - 1, to_string(last.status),
              index_info(req.index).name, last.indices[pos]);
  return 0;
}

int montecarlo(const std::string& data) {
  ParamSettings run_params;
  run_params.add("--duration", "duration_s", 20.0);
  const RunSpec nominal = run_params.apply(load_run(data + "/scenarios/qv-linear.yaml"));
  const MonteCarloInputs in = make_montecarlo_inputs(
      {{"qv", nominal}}, tuning::load_uncertainty(data + "/uncertainty/coefficients-20pct.yaml"));
  MonteCarloSettings s;
  s.samples = 8;
  s.requirements = parse_requirements({"RMS_e_L<=2.83"}, "code", "requirements");
  const MonteCarloResult r = run_montecarlo(in, s, in_memory());
  if (!r.outcome.complete) return 1;
  const MonteCarloSummary sum = summarize_montecarlo(in, s, r);
  for (const CaseSummary& c : sum.cases) {
    std::printf("montecarlo %s: %zu draws, ok %zu, diverged %zu, infeasible %zu, failed %zu\n",
                c.label.c_str(), s.samples, c.ok, c.diverged, c.infeasible, c.failed);
    std::printf("montecarlo %s: P(failure) = %.6f [%.6f, %.6f]\n", c.label.c_str(),
                c.p_failure.value, c.p_failure.lo, c.p_failure.hi);
  }
  return 0;
}

int sobol(const std::string& data) {
  SensitivityConfig cfg;
  cfg.method = SensMethod::kSobol;
  cfg.scenario_file = data + "/scenarios/qv-linear.yaml";
  cfg.run_params.add("--duration", "duration_s", 20.0);
  cfg.uncertainty_file = data + "/uncertainty/groups-6.yaml";
  cfg.controllers = {ControllerKind::kQV};
  cfg.samples = 16;
  const SensitivityResult r = run_sensitivity(cfg, in_memory());
  if (!r.complete || !r.files.empty()) return 1;
  std::printf("sobol: %zu factors, %zu samples, %zu runs, %zu results\n", r.factors.size(),
              cfg.samples, r.points.size(), r.sobol.size());
  for (const SobolResult& s : r.sobol) {
    for (std::size_t i = 0; i < r.factors.size(); ++i) {
      const tuning::Estimate& s1 = s.indices.first[i];
      const tuning::Estimate& st = s.indices.total[i];
      std::printf("sobol %s %s %s: S1 = %.6f [%.6f, %.6f], ST = %.6f [%.6f, %.6f]\n",
                  s.controller.c_str(), s.index.c_str(), r.factors[i].c_str(), s1.value, s1.lo,
                  s1.hi, st.value, st.lo, st.hi);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: studies_in_code DATA_DIR\n");
    return 2;
  }
  try {
    std::printf("auvdx %s\n", kVersion);
    const std::string data = argv[1];
    if (sweep(data) != 0 || montecarlo(data) != 0 || sobol(data) != 0) {
      std::fprintf(stderr, "studies_in_code: a study did not complete\n");
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "studies_in_code: %s\n", e.what());
    return 1;
  }
}
