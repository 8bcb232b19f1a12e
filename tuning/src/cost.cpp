// The cost over one or several cases, in double; the per-start objective.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>

#include "auvdx/core/errors.hpp"
#include "evaluate.hpp"

namespace auvdx::tuning {

namespace detail {

void for_each_index(std::size_t n, bool parallel, const std::function<void(std::size_t)>& f) {
  if (!parallel || n < 2) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  tbb::this_task_arena::isolate(
      [&] { tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) { f(i); }); });
}

std::vector<double> Objective::batch(const std::vector<std::vector<double>>& xs) {
  const std::size_t n =
      std::min<std::size_t>(xs.size(), static_cast<std::size_t>(std::max<long>(remaining(), 0)));
  std::vector<double> c(n);
  // Points in parallel; the cases of each point serially (one level of parallelism is enough).
  for_each_index(n, parallel_, [&](std::size_t i) {
    c[i] = aggregate(space_, case_costs(cases_, space_, xs[i], false));
  });
  for (std::size_t i = 0; i < n; ++i) record(xs[i], c[i]);
  return c;
}

void Objective::record(const std::vector<double>& x, double c) {
  ++evaluations_;
  history_cost.push_back(c);
  history_params.push_back(x);
  if (c < best_cost_) {
    best_cost_ = c;
    best_x_ = x;
  }
  if (opt_.show_progress && opt_.on_evaluation) opt_.on_evaluation(evaluations_, best_cost_);
}

}  // namespace detail

std::vector<CaseCost> case_costs(const std::vector<RunSetup>& cases, const SearchSpace& space,
                                 const std::vector<double>& x, bool parallel) {
  if (x.size() != space.free.size()) {
    throw std::invalid_argument("case_costs: point has " + std::to_string(x.size()) +
                                " values, the space " + std::to_string(space.free.size()));
  }
  std::vector<CaseCost> out(cases.size());
  detail::for_each_index(cases.size(), parallel, [&](std::size_t i) {
    out[i] = detail::run_case<double>(cases[i], space, x, 1.0, nullptr);
  });
  return out;
}

double cost(const std::vector<RunSetup>& cases, const SearchSpace& space,
            const std::vector<double>& x) {
  return detail::aggregate(space, case_costs(cases, space, x, true));
}

std::vector<double> start_point(const std::vector<RunSetup>& cases, const SearchSpace& space) {
  if (cases.empty()) throw std::invalid_argument("start_point: no cases");
  const RunSetup& s = cases.front();
  std::vector<double> x;
  for (const ParamSpec& p : space.free) {
    double v = p.name == "x_g"   ? s.x_g_m
               : p.name == "z_g" ? s.z_g_m
                                 : gain_ref(s.gains.gains, gain_index(p.name));
    x.push_back(std::clamp(v, p.lo, p.hi));
  }
  return x;
}

std::vector<RunSetup> apply_point(const std::vector<RunSetup>& cases, const SearchSpace& space,
                                  const std::vector<double>& x) {
  std::vector<RunSetup> out = cases;
  for (RunSetup& s : out) {
    for (std::size_t i = 0; i < space.free.size(); ++i) {
      const std::string& n = space.free[i].name;
      if (n == "x_g") {
        s.x_g_m = s.vehicle.x_g_m = x[i];
      } else if (n == "z_g") {
        s.z_g_m = s.vehicle.z_g_m = x[i];
      } else {
        gain_ref(s.gains.gains, gain_index(n)) = x[i];
      }
    }
  }
  return out;
}

}  // namespace auvdx::tuning
