#include "auvdx/tuning/space.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <utility>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/gains.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/core/yaml_reader.hpp"

namespace auvdx::tuning {

namespace {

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
  s.aggregate = kAggregateNames.parse(
      r.choice("aggregate", kAggregateNames.names(), std::string("mean")), file, "aggregate");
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
