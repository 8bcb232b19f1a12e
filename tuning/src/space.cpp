#include "auvdx/tuning/space.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <utility>
#include <variant>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/gains.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/core/yaml_reader.hpp"

namespace auvdx::tuning {

namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxDraws = 100000;

const char* const kAggregatesAllowed =
    "allowed: mean, worst, and over sampled draws quantile:Q or cvar:Q with Q in [0, 1], "
    "mean+K*std with K >= 0 (e.g. mean+2*std)";

}  // namespace

CaseAggregate parse_case_aggregate(const std::string& text, const std::string& source,
                                   const std::string& key) {
  if (text == "mean" || text == "worst") return kAggregateNames.parse(text, source, key);
  if (text.starts_with("quantile:") || text.starts_with("cvar:") || text.starts_with("mean+")) {
    return parse_robust_aggregate(text, source, key);
  }
  throw InputError(source, key,
                   "'" + text + "' is not an aggregate; " + std::string(kAggregatesAllowed));
}

std::string aggregate_spelling(const CaseAggregate& a) {
  if (const RobustAggregate* r = std::get_if<RobustAggregate>(&a)) return r->spelling();
  return kAggregateNames.name(std::get<Aggregate>(a));
}

namespace {

/// An integer-valued number in [lo, hi] (key optional when `def` is given).
double read_integer(YamlReader& r, const std::string& key, double lo, double hi,
                    std::optional<double> def = {}) {
  const double v = r.number(key, lo, hi, def);
  if (v != std::floor(v)) {
    r.fail(key, "value " + fmt_value(v) + " is not an integer; allowed: an integer in [" +
                    fmt_value(lo) + ", " + fmt_value(hi) + "]");
  }
  return v;
}

/// uncertainty: FILE, draws: K, sampling: random|sobol, seed: S (all or none).
void read_draws(YamlReader& r, SearchSpace& s) {
  const std::string& file = r.file();
  if (!r.has("uncertainty")) {
    for (const char* k : {"draws", "sampling", "seed"}) {
      if (r.has(k)) {
        r.fail(k,
               "is a setting of sampled draws, and the space has no uncertainty file; allowed: "
               "uncertainty: FILE with draws: K (and optionally sampling, seed), or none of "
               "them");
      }
    }
    for (const char* k : {"uncertainty", "draws", "sampling", "seed"}) r.accept(k);
    return;
  }
  const std::string given = r.string("uncertainty");
  if (!r.has("draws")) {
    r.fail("draws", "missing: the number K of sampled draws of '" + given +
                        "'; allowed: an integer in [2, " + std::to_string(kMaxDraws) + "]");
  }
  const double k = read_integer(r, "draws", 2, static_cast<double>(kMaxDraws));
  const SampleMethod m = kSampleMethodNames.parse(
      r.choice("sampling", kSampleMethodNames.names(), std::string("random")), file, "sampling");
  const double seed = read_integer(r, "seed", 0, 4294967295.0, 1.0);
  fs::path path(given);
  if (path.is_relative()) path = fs::path(file).parent_path() / path;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    r.fail("uncertainty", "'" + path.string() +
                              "' is not a file; allowed: an uncertainty file, its path relative to "
                              "the space file or absolute");
  }
  set_draws(s, load_uncertainty(path.lexically_normal().string()), static_cast<std::size_t>(k), m,
            static_cast<std::uint64_t>(seed));
}

SearchSpace parse(YamlReader& r) {
  const std::string& file = r.file();
  r.string("name", std::string());
  r.string("description", std::string());
  const auto names = free_parameter_names();
  std::vector<ParamSpec> free;
  std::vector<YamlReader> entries = r.children("free", true);
  if (entries.empty()) {
    r.fail("free", "missing or empty; allowed: a list of {name, lo, hi, scale} with name one of " +
                       join(names));
  }
  for (std::size_t i = 0; i < entries.size(); ++i) {
    YamlReader& e = entries[i];
    const std::string at = "free[" + std::to_string(i) + "]";
    if (!e.has("name")) throw InputError(file, at + ".name", "missing; allowed: " + join(names));
    ParamSpec p;
    p.name = e.string("name");
    for (const char* k : {"lo", "hi"}) {
      if (!e.has(k)) {
        throw InputError(file, at + "." + k, "missing; allowed: a finite number (lo < hi)");
      }
    }
    p.lo = e.number("lo", -INFINITY, INFINITY);
    p.hi = e.number("hi", -INFINITY, INFINITY);
    p.log = e.choice("scale", {"linear", "log"}, std::string("linear")) == "log";
    e.finish();
    free.push_back(p);
  }
  // Names, repeats and bounds are checked by make_space (one rule for files and code).
  SearchSpace s = make_space(std::move(free), file);
  if (auto w = r.child("weights", true)) {
    auto rd = [&](const char* k, double& dst) { dst = w->number(k, 0.0, INFINITY, dst); };
    rd("rms_e_L", s.weights.rms_e_L);
    rd("rms_e_A", s.weights.rms_e_A);
    rd("effort", s.weights.effort);
    rd("saturation", s.weights.saturation);
    rd("divergence_penalty", s.weights.divergence_penalty);
    w->finish();
  }
  s.aggregate = parse_case_aggregate(r.string("aggregate", std::string("mean")), file, "aggregate");
  read_draws(r, s);
  if (s.robust() && !s.draws) {
    r.fail("aggregate", "'" + s.aggregate_spelling() +
                            "' aggregates sampled draws, and the space has none; allowed without "
                            "draws: mean, worst (add uncertainty: FILE and draws: K for "
                            "quantile:Q, cvar:Q, mean+K*std)");
  }
  r.finish();
  return s;
}

}  // namespace

SearchSpace::SearchSpace(std::string file, std::vector<ParamSpec> free, Binding binding)
    : file(std::move(file)), free(std::move(free)), binding(std::move(binding)) {}

namespace {

/// The bounds of free[i] against the range its parameter accepts (see make_space).
void check_bounds(const ParamSpec& p, const Parameter& range, std::size_t i,
                  const std::string& source) {
  const std::string at = "free[" + std::to_string(i) + "]";
  const std::string allowed = std::string(range.lo_exclusive ? "(" : "[") + fmt_value(range.lo) +
                              ", " + fmt_value(range.hi) + "]" +
                              (range.unit.empty() ? "" : " " + range.unit);
  for (const auto& [key, v] : {std::pair{"lo", p.lo}, std::pair{"hi", p.hi}}) {
    const bool below = range.lo_exclusive ? !(v > range.lo) : !(v >= range.lo);
    if (!std::isfinite(v) || below || v > range.hi) {
      throw InputError(source, at + "." + key,
                       "bound " + fmt_value(v) + " of '" + p.name +
                           "' is outside the range the parameter accepts; allowed: " + allowed);
    }
  }
  if (!(p.lo < p.hi)) {
    throw InputError(source, at + ".lo",
                     "bounds of '" + p.name + "' are inverted or empty (lo = " + fmt_value(p.lo) +
                         ", hi = " + fmt_value(p.hi) + "); allowed: lo < hi");
  }
  if (p.log && !(p.lo > 0 && std::isfinite(p.hi / p.lo))) {
    throw InputError(source, at + ".lo",
                     "log scale for '" + p.name + "' needs 0 < lo < hi with a finite hi/lo (lo = " +
                         fmt_value(p.lo) + "); allowed: 0 < lo < hi, or scale: linear");
  }
}

}  // namespace

SearchSpace make_space(std::vector<ParamSpec> free, const std::string& source) {
  const std::vector<std::string> allowed = free_parameter_names();
  std::vector<std::string> names;
  for (std::size_t i = 0; i < free.size(); ++i) {
    const std::string& n = free[i].name;
    const std::string at = "free[" + std::to_string(i) + "].name";
    if (std::find(allowed.begin(), allowed.end(), n) == allowed.end()) {
      throw InputError(source, at, "unknown parameter '" + n + "'; allowed: " + join(allowed));
    }
    if (std::find(names.begin(), names.end(), n) != names.end()) {
      throw InputError(source, at, "parameter '" + n + "' given twice; allowed: each name once");
    }
    names.push_back(n);
  }
  Binding binding(names, source);
  for (std::size_t i = 0; i < free.size(); ++i) check_bounds(free[i], binding[i], i, source);
  return SearchSpace(source, std::move(free), std::move(binding));
}

double SearchSpace::aggregate_costs(std::span<const double> costs) const {
  AUVDX_ASSERT(!costs.empty(), "aggregate of no costs");
  if (const RobustAggregate* r = robust()) return r->apply(costs);
  double sum = 0, worst = -INFINITY;
  for (double c : costs) {
    sum += c;
    worst = std::max(worst, c);
  }
  return std::get<Aggregate>(aggregate) == Aggregate::kWorst
             ? worst
             : sum / static_cast<double>(costs.size());
}

namespace {

/// The same underlying parameter (free parameters are gains or the CG).
bool same_parameter(const Parameter& a, const Parameter& b) {
  if (a.kind != b.kind) return false;
  return a.kind != ParamKind::kGain || a.index == b.index;
}

}  // namespace

void set_draws(SearchSpace& space, UncertaintySpec spec, std::size_t count, SampleMethod sampling,
               std::uint64_t seed) {
  if (count < 2 || count > kMaxDraws) {
    throw InputError(space.file, "draws",
                     "value " + std::to_string(count) +
                         " is out of range; allowed: an integer in [2, " +
                         std::to_string(kMaxDraws) + "]");
  }
  if (spec.dimension() == 0) {
    throw InputError(space.file, "uncertainty",
                     "'" + spec.file + "' has no parameters; allowed: at least one");
  }
  if (sampling == SampleMethod::kSobol && spec.dimension() > sobol_max_dimension()) {
    throw InputError(space.file, "sampling",
                     "sobol points have at most " + std::to_string(sobol_max_dimension()) +
                         " coordinates, '" + spec.file + "' has " +
                         std::to_string(spec.dimension()) + " parameters; allowed: random");
  }
  for (std::size_t i = 0; i < space.binding.size(); ++i) {
    for (std::size_t j = 0; j < spec.binding.size(); ++j) {
      if (same_parameter(space.binding[i], spec.binding[j])) {
        throw InputError(space.file, "uncertainty",
                         "'" + space.free[i].name + "' is free (free[" + std::to_string(i) +
                             "]) and uncertain ('" + spec.binding[j].name + "', " +
                             spec.params[j].key + " of '" + spec.file +
                             "'); allowed: a parameter either tuned or drawn, not both");
      }
    }
  }
  auto d = std::make_shared<SampledDraws>();
  d->points = unit_samples(sampling, count, spec.dimension(), seed);
  d->spec = std::move(spec);
  d->count = count;
  d->sampling = sampling;
  d->seed = seed;
  space.draws = std::move(d);
}

std::vector<RunSpec> sampled_cases(const std::vector<RunSpec>& cases, const SearchSpace& space) {
  if (!space.draws) return cases;
  const SampledDraws& d = *space.draws;
  for (const RunSpec& c : cases) d.spec.check_nominal(c);
  std::vector<RunSpec> out;
  out.reserve(d.count * cases.size());
  for (std::size_t k = 0; k < d.count; ++k) {
    for (const RunSpec& c : cases) out.push_back(d.spec.draw(c, d.points.row(k)));
  }
  return out;
}

void check_least_squares(const SearchSpace& space) {
  const Aggregate* a = std::get_if<Aggregate>(&space.aggregate);
  if (a && *a == Aggregate::kMean) return;
  throw InputError(space.file, "aggregate",
                   "'" + space.aggregate_spelling() +
                       "' is not a sum of squares; allowed with --method ceres: mean (over the "
                       "cases and any sampled draws)");
}

std::vector<std::string> free_parameter_names() {
  std::vector<std::string> v;
  for (const auto& g : kGainInfo) v.emplace_back(g.name);
  v.emplace_back("x_g");
  v.emplace_back("z_g");
  return v;
}

SearchSpace parse_space(const std::string& yaml_text, const std::string& name) {
  YamlReader r = YamlReader::from_string(yaml_text, name);
  return parse(r);
}

SearchSpace load_space(const std::string& path) {
  YamlReader r = YamlReader::from_file(path);
  return parse(r);
}

double to_unit(const ParamSpec& p, double x) {
  if (p.log) return std::log(x / p.lo) / std::log(p.hi / p.lo);
  return (x - p.lo) / (p.hi - p.lo);
}

double from_unit(const ParamSpec& p, double u) {
  const double x = p.log ? p.lo * std::pow(p.hi / p.lo, u) : p.lo + u * (p.hi - p.lo);
  return std::clamp(x, p.lo, p.hi);
}

}  // namespace auvdx::tuning
