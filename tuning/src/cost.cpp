// The cost over one or several cases, in double; the per-start objective.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <optional>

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

double Objective::operator()(const std::vector<double>& x) {
  std::optional<double> c = opt_.memo ? opt_.memo->find(x) : std::nullopt;
  if (!c) {
    c = aggregate(space_, case_costs(cases_, space_, x, parallel_));
    simulated(x, *c);
  }
  record(x, *c);
  return *c;
}

std::vector<double> Objective::batch(const std::vector<std::vector<double>>& xs) {
  const std::size_t n =
      std::min<std::size_t>(xs.size(), static_cast<std::size_t>(std::max<long>(remaining(), 0)));
  std::vector<double> c(n);
  std::vector<std::size_t> todo;  // the points the memo does not hold
  for (std::size_t i = 0; i < n; ++i) {
    const std::optional<double> m = opt_.memo ? opt_.memo->find(xs[i]) : std::nullopt;
    if (m) {
      c[i] = *m;
    } else {
      todo.push_back(i);
    }
  }
  // Points in parallel; the cases of each point serially (one level of parallelism is enough).
  for_each_index(todo.size(), parallel_, [&](std::size_t k) {
    c[todo[k]] = aggregate(space_, case_costs(cases_, space_, xs[todo[k]], false));
  });
  for (std::size_t i : todo) simulated(xs[i], c[i]);
  for (std::size_t i = 0; i < n; ++i) record(xs[i], c[i]);
  return c;
}

void Objective::simulated(const std::vector<double>& x, double c) {
  ++computed_;
  if (opt_.memo) opt_.memo->add(x, c);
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

std::vector<CaseCost> case_costs(const std::vector<RunSpec>& cases, const SearchSpace& space,
                                 const std::vector<double>& x, bool parallel) {
  if (x.size() != space.free.size()) {
    throw std::invalid_argument("case_costs: point has " + std::to_string(x.size()) +
                                " values, the space " + std::to_string(space.free.size()));
  }
  std::vector<CaseCost> out(cases.size());
  detail::for_each_index(cases.size(), parallel, [&](std::size_t i) {
    out[i] = detail::run_case<double>(cases[i], space, x, 1.0, detail::NoResiduals{});
  });
  return out;
}

double cost(const std::vector<RunSpec>& cases, const SearchSpace& space,
            const std::vector<double>& x) {
  return detail::aggregate(space, case_costs(sampled_cases(cases, space), space, x, true));
}

std::vector<double> start_point(const std::vector<RunSpec>& cases, const SearchSpace& space) {
  if (cases.empty()) throw std::invalid_argument("start_point: no cases");
  std::vector<double> x = space.binding.values(cases.front());
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = std::clamp(x[i], space.free[i].lo, space.free[i].hi);
  }
  return x;
}

std::vector<RunSpec> apply_point(const std::vector<RunSpec>& cases, const SearchSpace& space,
                                 const std::vector<double>& x) {
  std::vector<RunSpec> out;
  out.reserve(cases.size());
  for (const RunSpec& s : cases) out.push_back(space.binding.apply(s, x, space.file));
  return out;
}

}  // namespace auvdx::tuning
