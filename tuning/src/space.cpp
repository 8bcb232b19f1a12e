#include "auvdx/tuning/space.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/gains.hpp"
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
  std::set<std::string> seen;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    YamlReader& e = entries[i];
    const std::string at = "free[" + std::to_string(i) + "]";
    if (!e.has("name")) throw InputError(file, at + ".name", "missing; allowed: " + join(names));
    ParamSpec p;
    p.name = e.string("name");
    if (std::find(names.begin(), names.end(), p.name) == names.end()) {
      throw InputError(file, at + ".name",
                       "unknown parameter '" + p.name + "'; allowed: " + join(names));
    }
    if (!seen.insert(p.name).second) {
      throw InputError(file, at + ".name",
                       "parameter '" + p.name + "' given twice; allowed: each name once");
    }
    for (const char* k : {"lo", "hi"}) {
      if (!e.has(k)) {
        throw InputError(file, at + "." + k, "missing; allowed: a finite number (lo < hi)");
      }
    }
    p.lo = e.number("lo", -INFINITY, INFINITY);
    p.hi = e.number("hi", -INFINITY, INFINITY);
    p.log = e.choice("scale", {"linear", "log"}, std::string("linear")) == "log";
    e.finish();
    if (!(p.lo < p.hi)) {
      std::ostringstream m;
      m << "bounds of '" << p.name << "' are inverted or empty (lo = " << p.lo << ", hi = " << p.hi
        << "); allowed: lo < hi";
      throw InputError(file, at + ".lo", m.str());
    }
    if (p.log && p.lo <= 0) {
      std::ostringstream m;
      m << "log scale for '" << p.name << "' needs positive bounds (lo = " << p.lo
        << "); allowed: 0 < lo < hi, or scale: linear";
      throw InputError(file, at + ".lo", m.str());
    }
    const int gi = gain_index(p.name);
    if (gi >= 0 && p.lo <= 0) {
      std::ostringstream m;
      m << "gain '" << p.name << "' must stay positive (lo = " << p.lo << "); allowed: lo > 0";
      throw InputError(file, at + ".lo", m.str());
    }
    free.push_back(p);
  }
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

SearchSpace make_space(std::vector<ParamSpec> free, const std::string& source) {
  SearchSpace s;
  s.file = source;
  std::vector<std::string> names;
  for (const ParamSpec& p : free) names.push_back(p.name);
  s.binding = Binding(names, source);
  s.free = std::move(free);
  return s;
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
  if (p.log) return p.lo * std::pow(p.hi / p.lo, u);
  return p.lo + u * (p.hi - p.lo);
}

}  // namespace auvdx::tuning
