// tune(): method dispatch, multi-start, NLopt and the role-ranked heuristic.
#include "auvdx/tuning/tuner.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <nlopt.hpp>
#include <random>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "evaluate.hpp"

namespace auvdx::tuning {

using detail::Objective;
using detail::StartResult;

namespace {

/// A method with its NLopt algorithms resolved.
struct Method {
  TuneMethodKind kind = TuneMethodKind::kNlopt;
  nlopt::algorithm alg = nlopt::LN_BOBYQA;
  bool has_local = false;
  nlopt::algorithm local = nlopt::LN_BOBYQA;
};

std::string joined_algorithms() {
  std::string s;
  for (const auto& n : nlopt_algorithm_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

void check_algorithm(const std::string& name, const std::string& method) {
  const auto names = nlopt_algorithm_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    throw InputError("--method", "method",
                     "unknown NLopt algorithm '" + name + "' in '" + method +
                         "'; allowed (derivative-free): " + joined_algorithms());
  }
}

nlopt::algorithm algorithm_of(const std::string& name) {
  return static_cast<nlopt::algorithm>(nlopt_algorithm_from_string(name.c_str()));
}

/// The methods as allowed in messages: "nlopt:ALG[+LOCAL], ceres, heuristic".
std::string method_spellings() {
  std::vector<std::string> v;
  for (const auto& [k, n] : kTuneMethodNames.entries) {
    v.push_back(std::string(n) + (k == TuneMethodKind::kNlopt ? ":ALG[+LOCAL]" : ""));
  }
  return join(v);
}

/// A method as given in code, checked by the rules of its spelling and resolved.
Method resolve_method(const TuneMethod& given) {
  const TuneMethod m = parse_tune_method(given.spelling());
  Method out;
  out.kind = m.kind;
  if (m.kind != TuneMethodKind::kNlopt) return out;
  out.alg = algorithm_of(m.algorithm);
  out.has_local = !m.local.empty();
  if (out.has_local) out.local = algorithm_of(m.local);
  return out;
}

/// The termination text of an NLopt result; the budgets are spelled as StopReason.
std::string nlopt_result_name(nlopt::result r) {
  static constexpr EnumNames<nlopt::result, 6> kNames{
      {{{nlopt::SUCCESS, "success"},
        {nlopt::STOPVAL_REACHED, "stopval reached"},
        {nlopt::FTOL_REACHED, "ftol reached (relative cost change < 1e-7)"},
        {nlopt::XTOL_REACHED, "xtol reached (step < 1e-5 of the box)"},
        {nlopt::ROUNDOFF_LIMITED, "roundoff limited"},
        {nlopt::FORCED_STOP, "forced stop"}}}};
  if (r == nlopt::MAXEVAL_REACHED) return kStopReasonNames.name(StopReason::kBudget);
  if (r == nlopt::MAXTIME_REACHED) return kStopReasonNames.name(StopReason::kWallTime);
  for (const auto& [v, n] : kNames.entries) {
    if (v == r) return n;
  }
  return "failure " + std::to_string(static_cast<int>(r));
}

/// NLopt in the unit box u ∈ [0,1]^n of the space.
StartResult nlopt_search(Objective& obj, const Method& m, const std::vector<double>& x0,
                         std::uint64_t seed) {
  const auto& sp = obj.space().free;
  const unsigned n = static_cast<unsigned>(sp.size());
  StartResult out;
  if (obj.remaining() <= 0) {
    out.termination = kStopReasonNames.name(StopReason::kBudget);
    return out;
  }
  nlopt::opt o(m.alg, n);
  o.set_lower_bounds(std::vector<double>(n, 0.0));
  o.set_upper_bounds(std::vector<double>(n, 1.0));
  o.set_maxeval(static_cast<int>(std::min<long>(obj.remaining(), 1L << 30)));
  if (obj.exhausted()) {
    out.termination = kStopReasonNames.name(obj.stop_reason());
    return out;
  }
  o.set_ftol_rel(1e-7);
  o.set_xtol_abs(1e-5);
  o.set_initial_step(0.25);
  if (m.has_local) {
    nlopt::opt local(m.local, n);
    local.set_ftol_rel(1e-7);
    local.set_xtol_abs(1e-5);
    local.set_initial_step(0.25);
    o.set_local_optimizer(local);
  }
  struct Ctx {
    Objective* obj;
    const std::vector<ParamSpec>* sp;
  } ctx{&obj, &sp};
  o.set_min_objective(
      [](unsigned nn, const double* u, double*, void* data) -> double {
        auto* c = static_cast<Ctx*>(data);
        std::vector<double> x(nn);
        for (unsigned i = 0; i < nn; ++i) {
          x[i] = from_unit((*c->sp)[i], std::clamp(u[i], 0.0, 1.0));
        }
        if (c->obj->exhausted()) throw nlopt::forced_stop();
        return (*c->obj)(x);
      },
      &ctx);
  std::vector<double> u(n);
  for (unsigned i = 0; i < n; ++i) u[i] = std::clamp(to_unit(sp[i], x0[i]), 0.0, 1.0);
  nlopt::srand(static_cast<unsigned long>(seed));  // NLopt's RNG is thread-local
  double f = 0;
  bool on_budget = false;  // ended by the evaluation or the wall-time budget
  try {
    const nlopt::result r = o.optimize(u, f);
    on_budget = r == nlopt::MAXEVAL_REACHED || r == nlopt::MAXTIME_REACHED;
    out.termination = nlopt_result_name(r);
  } catch (const nlopt::forced_stop&) {
    const StopReason why = obj.stop_reason();
    on_budget = why != StopReason::kInterrupted;
    out.termination = kStopReasonNames.name(why);
  } catch (const nlopt::roundoff_limited&) {
    out.termination = nlopt_result_name(nlopt::ROUNDOFF_LIMITED);
  } catch (const std::runtime_error& e) {
    // NLopt failure codes (e.g. an algorithm that cannot handle the setting) end this start.
    out.termination = std::string("nlopt failure: ") + e.what();
  }
  if ((obj.out_of_time() || obj.stopped()) && !on_budget) {
    out.termination = kStopReasonNames.name(obj.stop_reason());
  }
  return out;
}

/// Role of a parameter in the hand-tuning order: kinematic k → sliding λ → robust Γ →
/// adaptive β → boundary layer φ → CG offset.
int role_rank(const Parameter& p) {
  if (p.kind != ParamKind::kGain) return 5;
  return static_cast<int>(kGainInfo[p.index].role);
}

/// The role-ranked heuristic: parameters in role order, each by a 1-D search with the others
/// fixed — a 9-point grid over its whole range (log grid for a log-scaled parameter), then two
/// refinements of 4 points around the best at half and quarter grid spacing; a move is kept
/// only if it lowers the cost. Passes repeat until a pass improves the cost by less than
/// 1e-4 relative, or the budget runs out.
StartResult heuristic_search(Objective& obj, const std::vector<double>& x0) {
  const auto& sp = obj.space().free;
  const std::size_t n = sp.size();
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return role_rank(obj.space().binding[a]) < role_rank(obj.space().binding[b]);
  });
  StartResult out;
  std::vector<double> x = x0;
  double fx = obj(x);  // the start point is always evaluated first
  constexpr int kGrid = 9;
  int passes = 0;
  while (true) {
    ++passes;
    const double f_pass = fx;
    for (std::size_t idx : order) {
      if (obj.exhausted()) break;
      const ParamSpec& p = sp[idx];
      double u_best = std::clamp(to_unit(p, x[idx]), 0.0, 1.0);
      auto try_units = [&](const std::vector<double>& us) {
        std::vector<std::vector<double>> pts;
        std::vector<double> kept;
        for (double u : us) {
          u = std::clamp(u, 0.0, 1.0);
          if (std::abs(u - u_best) < 1e-12) continue;
          std::vector<double> xt = x;
          xt[idx] = from_unit(p, u);
          pts.push_back(std::move(xt));
          kept.push_back(u);
        }
        const std::vector<double> c = obj.batch(pts);
        for (std::size_t i = 0; i < c.size(); ++i) {
          if (c[i] < fx) {
            fx = c[i];
            u_best = kept[i];
            x[idx] = pts[i][idx];
          }
        }
      };
      std::vector<double> grid(kGrid);
      for (int i = 0; i < kGrid; ++i) grid[i] = static_cast<double>(i) / (kGrid - 1);
      try_units(grid);
      double h = 1.0 / (kGrid - 1);
      for (int level = 0; level < 2 && !obj.exhausted(); ++level) {
        const double c = u_best;
        try_units({c - 0.5 * h, c - 0.25 * h, c + 0.25 * h, c + 0.5 * h});
        h *= 0.5;
      }
    }
    if (obj.exhausted()) {
      out.termination = std::string(kStopReasonNames.name(obj.stop_reason())) + " after " +
                        std::to_string(passes) + " pass(es)";
      break;
    }
    if (f_pass - fx <= 1e-4 * std::abs(f_pass)) {
      out.termination = "no improvement in pass " + std::to_string(passes) + " (< 1e-4 relative)";
      break;
    }
  }
  return out;
}

/// Checks the space against each case's vehicle (CG within the hull, M ≻ 0 at the corners).
void validate_space(const std::vector<RunSpec>& cases, const SearchSpace& space) {
  if (space.free.empty()) {
    throw InputError(space.file, "free", "no free parameters; allowed: at least one");
  }
  for (std::size_t i = 0; i < space.free.size(); ++i) {
    const ParamSpec& p = space.free[i];
    if (p.name != "x_g" && p.name != "z_g") continue;
    for (const RunSpec& s : cases) {
      const VehicleParams& vp0 = s.vehicle().params();
      const double half = p.name == "x_g" ? 0.5 * vp0.length_m : 0.5 * vp0.height_m;
      if (std::abs(p.lo) > half || std::abs(p.hi) > half) {
        std::ostringstream m;
        m << "bounds [" << p.lo << ", " << p.hi << "] m of " << p.name << " leave the hull of "
          << vp0.name << "; allowed: |" << p.name << "| <= " << half << " m ("
          << (p.name == "x_g" ? "L/2" : "h/2") << ")";
        throw InputError(space.file, "free[" + std::to_string(i) + "]", m.str());
      }
      for (double v : {p.lo, p.hi}) {
        VehicleParams vp = vp0;
        (p.name == "x_g" ? vp.x_g_m : vp.z_g_m) = v;
        check_vehicle_physics(vp, space.file);
      }
    }
  }
}

}  // namespace

std::string TuneMethod::spelling() const {
  std::string s = kTuneMethodNames.name(kind);
  if (kind == TuneMethodKind::kNlopt) s += ":" + algorithm + (local.empty() ? "" : "+" + local);
  return s;
}

TuneMethod parse_tune_method(const std::string& m) {
  TuneMethod out;
  if (m.rfind("nlopt:", 0) == 0) {
    std::string rest = m.substr(6);
    const auto plus = rest.find('+');
    if (plus != std::string::npos) {
      out.local = rest.substr(plus + 1);
      check_algorithm(out.local, m);
      rest = rest.substr(0, plus);
    }
    check_algorithm(rest, m);
    out.algorithm = rest;
    const std::string& n = rest;
    const bool has_local = plus != std::string::npos;
    const bool needs_local = n.find("MLSL") != std::string::npos || n.rfind("AUGLAG", 0) == 0;
    if (needs_local && !has_local) {
      throw InputError("--method", "method",
                       "'" + n + "' needs a local optimiser; allowed: nlopt:" + n +
                           "+LN_BOBYQA (or another LN_* algorithm)");
    }
    if (has_local && !needs_local) {
      throw InputError("--method", "method",
                       "'" + n +
                           "' takes no local optimiser; allowed: +LOCAL only with "
                           "GN_MLSL, GN_MLSL_LDS, G_MLSL, G_MLSL_LDS, AUGLAG");
    }
    return out;
  }
  for (const auto& [k, n] : kTuneMethodNames.entries) {
    if (k != TuneMethodKind::kNlopt && m == n) {
      out.kind = k;
      return out;
    }
  }
  throw InputError("--method", "method",
                   "'" + m + "' is not a method; allowed: " + method_spellings());
}

std::vector<std::string> nlopt_algorithm_names() {
  std::vector<std::string> v;
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a) {
    const char* s = nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a));
    if (s == nullptr) continue;
    const std::string n = s;
    // Gradient-based algorithms (LD_*, GD_*, and the _NOSCAL/_ORIG variants of those) need
    // ∇J, which only the ceres method provides.
    if (n.rfind("LD_", 0) == 0 || n.rfind("GD_", 0) == 0) continue;
    v.push_back(n);
  }
  return v;
}

namespace {

void check_options(const std::vector<RunSpec>& cases, const SearchSpace& space,
                   const TuneOptions& opt, const Method& method) {
  if (cases.empty()) throw std::invalid_argument("tune: no cases");
  if (method.kind == TuneMethodKind::kCeres) check_least_squares(space);
  if (opt.budget < 1) {
    throw InputError("--budget", "budget", "must be at least 1; allowed: an integer >= 1");
  }
  if (opt.starts < 1) {
    throw InputError("--starts", "starts", "must be at least 1; allowed: an integer >= 1");
  }
  validate_space(cases, space);
}

/// Start points: start 0 is the given point, the others uniform in the unit box from a
/// generator seeded by (seed, start) alone, so they do not depend on the thread count.
std::vector<std::vector<double>> start_points(const std::vector<RunSpec>& cases,
                                              const SearchSpace& space, const TuneOptions& opt) {
  std::vector<std::vector<double>> x0(opt.starts);
  x0[0] = start_point(cases, space);
  for (int k = 1; k < opt.starts; ++k) {
    std::seed_seq seq{static_cast<std::uint32_t>(opt.seed),
                      static_cast<std::uint32_t>(opt.seed >> 32), static_cast<std::uint32_t>(k)};
    std::mt19937_64 rng(seq);
    for (std::size_t i = 0; i < space.free.size(); ++i) {
      const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
      x0[k].push_back(from_unit(space.free[i], u));
    }
  }
  return x0;
}

struct StartRun {
  std::shared_ptr<Objective> obj;
  StartResult res;
};

/// The starts are the points of one study on the engine (results by start index, so
/// identical for any thread count). Each start watches the stop token itself, so every
/// start is scheduled and a stopped one ends at once with its start point evaluated.
std::vector<StartRun> run_starts(const std::vector<RunSpec>& cases, const SearchSpace& space,
                                 const TuneOptions& opt, const Method& method,
                                 const std::vector<std::vector<double>>& x0) {
  const int starts = opt.starts;
  const bool parallel = opt.jobs != 1;
  auto objective = [&](std::size_t k) {
    const long share = opt.budget / starts + (static_cast<long>(k) < opt.budget % starts ? 1 : 0);
    return std::make_shared<Objective>(cases, space, parallel, std::max<long>(share, 1),
                                       opt.max_wall_s, opt);
  };
  Study<StartRun> study;
  study.size = static_cast<std::size_t>(starts);
  study.evaluate = [&](std::size_t k) {
    StartRun sr;
    sr.obj = objective(k);
    Objective& obj = *sr.obj;
    const std::uint64_t seed = opt.seed * 1000003ULL + k;
    switch (method.kind) {
      case TuneMethodKind::kNlopt:
        obj(x0[k]);  // the start point is always evaluated first
        sr.res = nlopt_search(obj, method, x0[k], seed);
        break;
      case TuneMethodKind::kCeres:
        sr.res = detail::ceres_search(obj, x0[k]);
        break;
      case TuneMethodKind::kHeuristic:
        sr.res = heuristic_search(obj, x0[k]);
        break;
    }
    return sr;
  };
  // A start moves between processes (MPI) as its result and its evaluation history, bit for
  // bit; decoding replays the history into a fresh objective (same best point and counts).
  // The start's index is not known to decode: the budget share only matters while searching.
  study.encode = [](const StartRun& sr) {
    using namespace engine_detail;
    std::string b;
    put_bytes(b, sr.res.termination);
    put_u64(b, static_cast<std::uint64_t>(sr.res.jacobian_evaluations));
    put_u64(b, std::bit_cast<std::uint64_t>(sr.res.ceres_start_cost));
    put_u64(b, std::bit_cast<std::uint64_t>(sr.res.ceres_final_cost));
    put_u64(b, sr.obj->history_cost.size());
    for (std::size_t i = 0; i < sr.obj->history_cost.size(); ++i) {
      put_u64(b, std::bit_cast<std::uint64_t>(sr.obj->history_cost[i]));
      put_u64(b, sr.obj->history_params[i].size());
      for (double x : sr.obj->history_params[i]) put_u64(b, std::bit_cast<std::uint64_t>(x));
    }
    return b;
  };
  study.decode = [&](const std::string& b) {
    using namespace engine_detail;
    std::size_t pos = 0;
    StartRun sr;
    sr.res.termination = get_bytes(b, pos);
    sr.res.jacobian_evaluations = static_cast<long>(get_u64(b, pos));
    sr.res.ceres_start_cost = std::bit_cast<double>(get_u64(b, pos));
    sr.res.ceres_final_cost = std::bit_cast<double>(get_u64(b, pos));
    sr.obj = objective(0);
    const std::size_t n = get_u64(b, pos);
    for (std::size_t i = 0; i < n; ++i) {
      const double c = std::bit_cast<double>(get_u64(b, pos));
      std::vector<double> x(get_u64(b, pos));
      for (double& v : x) v = std::bit_cast<double>(get_u64(b, pos));
      // The writer keeps what another process simulated, for a resumed run.
      if (opt.memo && !opt.memo->find(x)) opt.memo->add(x, c);
      sr.obj->record(x, c);
    }
    return sr;
  };
  EngineOptions eo;
  eo.jobs = opt.jobs;
  eo.backend = opt.backend;
  std::vector<std::optional<StartRun>> stored;
  run_study(study, stored, eo);
  std::vector<StartRun> runs = take_results(std::move(stored));
  // A start stopped before its first evaluation (interrupted at once) still reports its start.
  for (int k = 0; k < starts; ++k) {
    if (runs[k].obj->history_cost.empty()) (*runs[k].obj)(x0[k]);
  }
  return runs;
}

/// The best start's point and the history of every start, in start order.
TuneResult merge_starts(const std::vector<StartRun>& runs, const std::vector<double>& x0,
                        const TuneOptions& opt) {
  const int starts = static_cast<int>(runs.size());
  TuneResult r;
  r.method = opt.method;
  int best = 0;
  for (int k = 1; k < starts; ++k) {
    if (runs[k].obj->best_cost() < runs[best].obj->best_cost()) best = k;
  }
  r.best_start = best;
  r.start_cost = runs[0].obj->history_cost.front();
  r.final_cost = runs[best].obj->best_cost();
  r.final_params = runs[best].obj->best_x();
  r.start_params = x0;
  r.evaluations = 0;
  for (const StartRun& sr : runs) {
    const Objective& o = *sr.obj;
    r.evaluations += o.evaluations();
    r.computed += o.computed();
    r.history_cost.insert(r.history_cost.end(), o.history_cost.begin(), o.history_cost.end());
    r.history_params.insert(r.history_params.end(), o.history_params.begin(),
                            o.history_params.end());
    r.jacobian_evaluations += sr.res.jacobian_evaluations;
  }
  r.termination =
      (starts > 1 ? "start " + std::to_string(best) + " of " + std::to_string(starts) + ": "
                  : std::string()) +
      runs[best].res.termination;
  r.ceres_start_cost = runs[0].res.ceres_start_cost;
  r.ceres_final_cost = runs[best].res.ceres_final_cost;
  return r;
}

}  // namespace

TuneResult tune(const std::vector<RunSpec>& cases, const SearchSpace& space,
                const TuneOptions& opt) {
  const Method method = resolve_method(opt.method);
  check_options(cases, space, opt, method);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::vector<double>> x0 = start_points(cases, space, opt);
  // Every evaluation runs each case under each sampled draw (the cases alone without draws).
  const std::vector<RunSpec> sampled = sampled_cases(cases, space);
  const std::vector<StartRun> runs = run_starts(sampled, space, opt, method, x0);
  TuneResult r = merge_starts(runs, x0[0], opt);
  const RunSpec tuned = apply_point({cases.front()}, space, r.final_params).front();
  r.gains = tuned.controller().gains;
  const std::string spelled = opt.method.spelling();
  r.gains.name = "tuned (" + spelled + ")";
  r.gains.source = "auvdx tune --method " + spelled + " from '" +
                   cases.front().controller().gains.name + "', cost " +
                   std::to_string(r.start_cost) + " -> " + std::to_string(r.final_cost);
  r.x_g_m = tuned.vehicle().x_g_m();
  r.z_g_m = tuned.vehicle().z_g_m();
  r.tuned = tuned;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace auvdx::tuning
