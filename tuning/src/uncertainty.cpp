// Uncertainty files: distributions, their inverse CDFs, and the map from unit points to runs.
#include "auvdx/tuning/uncertainty.hpp"

#include <algorithm>
#include <boost/math/special_functions/erf.hpp>
#include <cmath>
#include <numeric>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/yaml_reader.hpp"

// GCC 12 reports a false -Wrestrict inside std::string concatenation (GCC bug 105329).
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

namespace auvdx::tuning {

namespace {

const double kSqrt2 = std::sqrt(2.0);

/// Φ⁻¹(p) for p in (0, 1).
double normal_quantile(double p) {
  return -kSqrt2 * boost::math::erfc_inv(2.0 * p);
}
/// Φ(x) and the survival Q(x) = 1 − Φ(x), each accurate in its own tail.
double normal_cdf(double x) {
  return 0.5 * std::erfc(-x / kSqrt2);
}
double normal_sf(double x) {
  return 0.5 * std::erfc(x / kSqrt2);
}

double clamp_unit(double u, double eps) {
  if (!(u >= eps)) return eps;  // also maps NaN to the lower end
  return std::min(u, 1.0 - eps);
}

void require_finite(double v, const std::string& source, const std::string& key) {
  if (!std::isfinite(v)) {
    throw InputError(source, key, "value " + fmt_value(v) + " is not finite; allowed: a number");
  }
}

void require_positive(double v, const std::string& source, const std::string& key,
                      const char* hint) {
  if (!(std::isfinite(v) && v > 0)) {
    throw InputError(source, key,
                     "value " + fmt_value(v) + " must be positive; allowed: a number > 0" + hint);
  }
}

void require_order(double lo, double hi, const std::string& source, const std::string& key) {
  require_finite(lo, source, key + ".lo");
  require_finite(hi, source, key + ".hi");
  if (!(lo < hi)) {
    throw InputError(source, key + ".lo",
                     "lo = " + fmt_value(lo) + " is not below hi = " + fmt_value(hi) +
                         "; allowed: lo < hi (for a single value write fixed: v)");
  }
}

std::string range_text(const Parameter& p) {
  std::string text = p.lo_exclusive ? "(" : "[";
  text += fmt_value(p.lo);
  text += ", ";
  text += fmt_value(p.hi);
  text += p.hi_exclusive ? ")" : "]";
  if (!p.unit.empty()) text += " " + p.unit;
  return text;
}

/// InputError unless [a, b] lies in the parameter's allowed range.
void check_inside(const Parameter& p, double a, double b, const std::string& source,
                  const std::string& key, const std::string& what, const std::string& hint) {
  const bool below = p.lo_exclusive ? !(a > p.lo) : !(a >= p.lo);
  const bool above = p.hi_exclusive ? !(b < p.hi) : !(b <= p.hi);
  if (below || above) {
    throw InputError(source, key,
                     what + " spans [" + fmt_value(a) + ", " + fmt_value(b) +
                         "], outside the range of '" + p.name + "'; allowed: values in " +
                         range_text(p) + hint);
  }
}

/// For unbounded distributions: how far their draws reach, and how to bound them.
std::string range_hint(const Distribution& d) {
  if (d.kind() != DistKind::kNormal && d.kind() != DistKind::kLognormal) return "";
  return " (normal draws reach about 8.2 standard deviations; bound them with truncated_normal)";
}

}  // namespace

Distribution Distribution::fixed(double v, const std::string& source, const std::string& key) {
  require_finite(v, source, key);
  return Distribution(DistKind::kFixed, {v});
}

Distribution Distribution::uniform(double lo, double hi, const std::string& source,
                                   const std::string& key) {
  require_order(lo, hi, source, key);
  return Distribution(DistKind::kUniform, {lo, hi});
}

Distribution Distribution::normal(double mean, double std, const std::string& source,
                                  const std::string& key) {
  require_finite(mean, source, key + ".mean");
  require_positive(std, source, key + ".std", " (for zero variance write fixed: v)");
  return Distribution(DistKind::kNormal, {mean, std});
}

Distribution Distribution::lognormal(double mu, double sigma, const std::string& source,
                                     const std::string& key) {
  require_finite(mu, source, key + ".mu");
  require_positive(sigma, source, key + ".sigma", " (for zero variance write fixed: v)");
  Distribution d(DistKind::kLognormal, {mu, sigma});
  const auto [a, b] = d.sampled_range();
  if (!(a > 0 && std::isfinite(b))) {
    throw InputError(source, key + ".sigma",
                     "mu and sigma give values beyond the double range; allowed: |mu| + 8.2 sigma "
                     "below about 700");
  }
  return d;
}

Distribution Distribution::truncated_normal(double mean, double std, double lo, double hi,
                                            const std::string& source, const std::string& key) {
  require_finite(mean, source, key + ".mean");
  require_positive(std, source, key + ".std", " (for zero variance write fixed: v)");
  require_order(lo, hi, source, key);
  const double a = (lo - mean) / std, b = (hi - mean) / std;
  const double mass = a > 0 ? normal_sf(a) - normal_sf(b) : normal_cdf(b) - normal_cdf(a);
  if (!(mass > 1e-300)) {
    throw InputError(source, key + ".lo",
                     "[lo, hi] lies too far in the tail of the normal (" + fmt_value(a) + " to " +
                         fmt_value(b) +
                         " standard deviations) to hold any probability; allowed: an interval "
                         "within about 37 standard deviations of the mean");
  }
  return Distribution(DistKind::kTruncatedNormal, {mean, std, lo, hi});
}

Distribution Distribution::discrete(std::vector<double> values, std::vector<double> weights,
                                    const std::string& source, const std::string& key) {
  if (values.size() < 2) {
    throw InputError(source, key + ".values",
                     "needs at least two values; allowed: a list of 2 or more distinct numbers "
                     "(for a single value write fixed: v)");
  }
  if (weights.empty()) weights.assign(values.size(), 1.0);
  if (weights.size() != values.size()) {
    throw InputError(source, key + ".weights",
                     std::to_string(weights.size()) + " weights for " +
                         std::to_string(values.size()) + " values; allowed: one weight per value");
  }
  for (std::size_t k = 0; k < values.size(); ++k) {
    require_finite(values[k], source, key + ".values");
    require_positive(weights[k], source, key + ".weights", " for every weight");
  }
  std::vector<std::size_t> order(values.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](auto i, auto j) { return values[i] < values[j]; });
  const double total = std::accumulate(weights.begin(), weights.end(), 0.0);
  Distribution d(DistKind::kDiscrete, {});
  double cum = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (k > 0 && values[order[k]] == values[order[k - 1]]) {
      throw InputError(source, key + ".values",
                       "value " + fmt_value(values[order[k]]) +
                           " is given twice; allowed: distinct values (add their weights)");
    }
    d.params_.push_back(values[order[k]]);
    d.probs_.push_back(weights[order[k]] / total);
    cum += weights[order[k]] / total;
    d.cumulative_.push_back(cum);
  }
  d.cumulative_.back() = 1.0;
  return d;
}

double Distribution::quantile(double u) const {
  const std::vector<double>& p = params_;
  switch (kind_) {
    case DistKind::kFixed:
      return p[0];
    case DistKind::kUniform:
      return std::clamp(p[0] + clamp_unit(u, 0.0) * (p[1] - p[0]), p[0], p[1]);
    case DistKind::kNormal:
      return p[0] + p[1] * normal_quantile(clamp_unit(u, kUnitClamp));
    case DistKind::kLognormal:
      return std::exp(p[0] + p[1] * normal_quantile(clamp_unit(u, kUnitClamp)));
    case DistKind::kTruncatedNormal: {
      const double a = (p[2] - p[0]) / p[1], b = (p[3] - p[0]) / p[1], v = clamp_unit(u, 0.0);
      double z = 0;
      if (a > 0) {  // both bounds in the upper tail: work with survival probabilities
        const double sa = normal_sf(a), sb = normal_sf(b);
        z = kSqrt2 * boost::math::erfc_inv(2.0 * std::clamp(sa - v * (sa - sb), sb, sa));
      } else {
        const double ca = normal_cdf(a), cb = normal_cdf(b);
        const double t = std::clamp(ca + v * (cb - ca), ca, cb);
        z = t <= 0 ? a : t >= 1 ? b : normal_quantile(t);
      }
      return std::clamp(p[0] + p[1] * z, p[2], p[3]);
    }
    case DistKind::kDiscrete: {
      const double v = clamp_unit(u, 0.0);
      const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), v);
      const auto k = static_cast<std::size_t>(it - cumulative_.begin());
      return p[std::min(k, p.size() - 1)];
    }
  }
  AUVDX_ASSERT(false, "unknown distribution kind");
}

std::pair<double, double> Distribution::sampled_range() const {
  switch (kind_) {
    case DistKind::kFixed:
      return {params_[0], params_[0]};
    case DistKind::kUniform:
      return {params_[0], params_[1]};
    case DistKind::kTruncatedNormal:
      return {params_[2], params_[3]};
    case DistKind::kDiscrete:
      return {params_.front(), params_.back()};
    case DistKind::kNormal:
    case DistKind::kLognormal:
      return {quantile(0.0), quantile(1.0)};
  }
  AUVDX_ASSERT(false, "unknown distribution kind");
}

std::string Distribution::describe() const {
  const std::vector<double>& p = params_;
  switch (kind_) {
    case DistKind::kFixed:
      return "fixed " + fmt_value(p[0]);
    case DistKind::kUniform:
      return "uniform [" + fmt_value(p[0]) + ", " + fmt_value(p[1]) + "]";
    case DistKind::kNormal:
      return "normal (mean " + fmt_value(p[0]) + ", std " + fmt_value(p[1]) + ")";
    case DistKind::kLognormal:
      return "lognormal (median " + fmt_value(std::exp(p[0])) + ", sigma " + fmt_value(p[1]) + ")";
    case DistKind::kTruncatedNormal:
      return "truncated normal (mean " + fmt_value(p[0]) + ", std " + fmt_value(p[1]) + ", [" +
             fmt_value(p[2]) + ", " + fmt_value(p[3]) + "])";
    case DistKind::kDiscrete: {
      std::string s = "discrete {";
      for (std::size_t k = 0; k < p.size(); ++k) {
        s += (k ? ", " : "") + fmt_value(p[k]) + ": " + fmt_value(probs_[k]);
      }
      return s + "}";
    }
  }
  AUVDX_ASSERT(false, "unknown distribution kind");
}

UncertaintySpec make_uncertainty(std::vector<UncertainParam> params, const std::string& source) {
  UncertaintySpec s;
  s.file = source;
  std::vector<Parameter> bound;
  for (std::size_t i = 0; i < params.size(); ++i) {
    UncertainParam& u = params[i];
    if (u.key.empty()) u.key = u.name;
    const std::string& key = u.key;
    Parameter p;
    try {
      p = resolve_parameter(u.name, source);
    } catch (const InputError& e) {
      throw InputError(source, key + ".name", "'" + u.name + "': " + e.problem());
    }
    if (p.is_switch()) {
      throw InputError(source, key + ".name",
                       "'" + u.name +
                           "' is a switch (0 or 1), not a quantity to draw; allowed: a "
                           "continuous parameter");
    }
    for (std::size_t k = 0; k < bound.size(); ++k) {
      if (bound[k].kind == p.kind && bound[k].index == p.index && bound[k].field == p.field) {
        throw InputError(source, key + ".name",
                         "parameter '" + u.name + "' is already uncertain in " + params[k].key +
                             "; allowed: each parameter once");
      }
    }
    if (u.relative &&
        (p.kind == ParamKind::kInitialPoseOffset || p.kind == ParamKind::kDisturbancePhase)) {
      throw InputError(source, key + ".relative",
                       "'" + u.name +
                           "' is an offset whose nominal is 0, so a relative draw would always "
                           "be 0; allowed: relative: false");
    }
    if (!u.relative) {
      const auto [a, b] = u.dist.sampled_range();
      check_inside(p, a, b, source, key + "." + kDistNames.name(u.dist.kind()),
                   "the distribution " + u.dist.describe(), range_hint(u.dist));
    }
    bound.push_back(std::move(p));
  }
  s.params = std::move(params);
  s.binding = Binding(std::move(bound));
  return s;
}

void UncertaintySpec::check_nominal(const RunSpec& nominal) const {
  const std::vector<double> nom = binding.values(nominal);
  for (std::size_t i = 0; i < dimension(); ++i) {
    const UncertainParam& u = params[i];
    if (!u.relative) continue;
    if (nom[i] == 0 && u.dist.kind() != DistKind::kFixed) {
      throw InputError(file, u.key + ".relative",
                       "the nominal value of '" + binding[i].name +
                           "' is 0, so a relative draw would always be 0; allowed: relative: "
                           "false with absolute values");
    }
    const auto [a, b] = u.dist.sampled_range();
    const double x = nom[i] * a, y = nom[i] * b;
    check_inside(binding[i], std::min(x, y), std::max(x, y), file,
                 u.key + "." + kDistNames.name(u.dist.kind()),
                 "the nominal " + fmt_value(nom[i]) + " times " + u.dist.describe(),
                 range_hint(u.dist));
  }
}

std::vector<double> UncertaintySpec::values(const RunSpec& nominal,
                                            std::span<const double> unit_point) const {
  AUVDX_ASSERT(unit_point.size() == dimension(), "one unit coordinate per uncertain parameter");
  std::vector<double> nom;
  if (std::any_of(params.begin(), params.end(),
                  [](const UncertainParam& u) { return u.relative; })) {
    nom = binding.values(nominal);
  }
  std::vector<double> out(dimension());
  for (std::size_t i = 0; i < dimension(); ++i) {
    const double q = params[i].dist.quantile(unit_point[i]);
    out[i] = params[i].relative ? nom[i] * q : q;
    binding.check_value(i, out[i], file);
  }
  return out;
}

RunSpec UncertaintySpec::draw(const RunSpec& nominal, std::span<const double> unit_point) const {
  return binding.apply(nominal, values(nominal, unit_point), file);
}

namespace {

double required(YamlReader& c, const std::string& key) {
  if (!c.has(key)) c.fail(key, "missing; required, a number");
  return c.number(key, -INFINITY, INFINITY);
}

Distribution read_distribution(YamlReader& e, DistKind kind, const std::string& name) {
  const std::string& file = e.file();
  if (kind == DistKind::kFixed) {
    return Distribution::fixed(e.number(name, -INFINITY, INFINITY), file, e.key_path(name));
  }
  YamlReader c = *e.child(name);
  const std::string at = c.key_path("");
  Distribution d = Distribution::fixed(0.0);
  switch (kind) {
    case DistKind::kUniform:
      d = Distribution::uniform(required(c, "lo"), required(c, "hi"), file, at);
      break;
    case DistKind::kNormal:
      d = Distribution::normal(required(c, "mean"), required(c, "std"), file, at);
      break;
    case DistKind::kLognormal: {
      if (c.has("median") == c.has("mu")) {
        c.fail(c.has("mu") ? "mu" : "median",
               "give exactly one of median and mu; allowed: median (> 0) or mu (= ln median)");
      }
      const double mu = c.has("mu") ? required(c, "mu") : std::log(c.positive("median", INFINITY));
      d = Distribution::lognormal(mu, required(c, "sigma"), file, at);
      break;
    }
    case DistKind::kTruncatedNormal: {
      const double mean = required(c, "mean"), std = required(c, "std");
      d = Distribution::truncated_normal(mean, std, required(c, "lo"), required(c, "hi"), file, at);
      break;
    }
    case DistKind::kDiscrete: {
      std::vector<double> values = c.numbers("values", 1, 1000000);
      std::vector<double> weights;
      if (c.has("weights")) weights = c.numbers("weights", 1, 1000000);
      d = Distribution::discrete(std::move(values), std::move(weights), file, at);
      break;
    }
    case DistKind::kFixed:
      break;
  }
  c.finish();
  return d;
}

UncertainParam read_entry(YamlReader& e) {
  const std::vector<std::string> dists = kDistNames.names();
  const std::string allowed_dists = "exactly one of " + join(dists);
  if (!e.has("name")) e.fail("name", "missing; required, a bindable parameter name");
  UncertainParam u{e.string("name"), Distribution::fixed(0.0), e.boolean("relative", false),
                   e.key_path("")};
  std::string dist_key;
  for (const std::string& k : e.keys()) {
    if (k == "name" || k == "relative") continue;
    if (std::find(dists.begin(), dists.end(), k) == dists.end()) {
      e.fail(k, "unknown key; allowed here: name, relative, " + join(dists));
    }
    if (!dist_key.empty()) {
      e.fail(k, "a second distribution (after '" + dist_key + "'); allowed: " + allowed_dists);
    }
    dist_key = k;
  }
  if (dist_key.empty()) e.fail("", "no distribution; allowed: " + allowed_dists);
  u.dist = read_distribution(e, kDistNames.parse(dist_key, e.file(), e.key_path("")), dist_key);
  e.finish();
  return u;
}

UncertaintySpec parse(YamlReader& r) {
  const std::string name = r.string("name", std::string());
  const std::string description = r.string("description", std::string());
  std::vector<YamlReader> entries = r.children("parameters", true);
  if (entries.empty()) {
    r.fail("parameters",
           "missing or empty; allowed: a list of {name, relative, <distribution>} with the "
           "distribution one of " +
               join(kDistNames.names()));
  }
  std::vector<UncertainParam> params;
  for (YamlReader& e : entries) params.push_back(read_entry(e));
  r.finish();
  UncertaintySpec s = make_uncertainty(std::move(params), r.file());
  s.name = name;
  s.description = description;
  return s;
}

}  // namespace

UncertaintySpec load_uncertainty(const std::string& path) {
  YamlReader r = YamlReader::from_file(path);
  return parse(r);
}

UncertaintySpec parse_uncertainty(const std::string& text, const std::string& name) {
  YamlReader r = YamlReader::from_string(text, name);
  return parse(r);
}

}  // namespace auvdx::tuning
