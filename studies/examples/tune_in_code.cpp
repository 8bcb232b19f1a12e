// Example (b): gains tuned from code. The run of example (a) (built in code), a search space
// over three gains made with tuning::make_space, a small NLopt budget; prints the cost before
// and after and the tuned gains.
#include <auvdx/auvdx.hpp>
#include <cmath>
#include <cstdio>
#include <exception>
#include <vector>

#include "ropos_run.hpp"

int main() {
  try {
    std::printf("auvdx %s\n", auvdx::kVersion);
    const std::vector<auvdx::RunSpec> cases{
        auvdx::RunSpec(example::ropos(), example::qv_gains_26(), example::linear_scenario(100.0))};
    // Names are bound once here; an unknown name fails now, listing the allowed ones.
    const auvdx::tuning::SearchSpace space = auvdx::tuning::make_space({
        {"k_x", 0.02, 2.0, true},
        {"k_theta", 0.1, 10.0, true},
        {"k_psi", 0.08, 8.0, true},
    });
    auvdx::tuning::TuneOptions opt;
    opt.method = auvdx::tuning::parse_tune_method("nlopt:LN_BOBYQA");
    opt.budget = 30;
    opt.seed = 1;
    opt.jobs = 2;
    opt.show_progress = false;
    const auvdx::tuning::TuneResult r = auvdx::tuning::tune(cases, space, opt);

    std::printf("start cost = %.6f\n", r.start_cost);
    std::printf("final cost = %.6f\n", r.final_cost);
    std::printf("evaluations = %ld (%s)\n", r.evaluations, r.termination.c_str());
    for (std::size_t i = 0; i < space.free.size(); ++i) {
      std::printf("  %s: %.4g -> %.4g\n", space.free[i].name.c_str(), r.start_params[i],
                  r.final_params[i]);
    }
    // The tuned run, re-simulated: its cost is the reported one.
    const double check = auvdx::tuning::cost(cases, space, r.final_params);
    std::printf("re-evaluated final cost = %.6f\n", check);
    const bool same = std::abs(check - r.final_cost) <= 1e-9 * std::abs(r.final_cost);
    const bool improved = r.final_cost < r.start_cost && same;
    std::printf("improved: %s\n", improved ? "yes" : "no");
    return improved && r.evaluations <= opt.budget ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tune_in_code: %s\n", e.what());
    return 1;
  }
}
