#include "auvdx/tuning/space.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/gains.hpp"

namespace auvdx::tuning {

namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

/// Keys of a mapping must be among `allowed`.
void check_keys(const YAML::Node& n, const std::string& file, const std::string& path,
                const std::vector<std::string>& allowed) {
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    bool ok = false;
    for (const auto& a : allowed) ok |= (a == k);
    if (!ok) {
      throw InputError(file, path + k, "unknown key; allowed: " + join(allowed));
    }
  }
}

double read_number(const YAML::Node& n, const std::string& file, const std::string& key) {
  double v = 0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    throw InputError(file, key, "not a number; allowed: a finite number");
  }
  if (!std::isfinite(v)) throw InputError(file, key, "not finite; allowed: a finite number");
  return v;
}

SearchSpace parse(const YAML::Node& root, const std::string& file) {
  if (!root.IsMap()) throw InputError(file, "", "not a YAML mapping; allowed: a space file");
  check_keys(root, file, "", {"name", "description", "free", "weights", "aggregate"});
  SearchSpace s;
  s.file = file;
  const auto names = free_parameter_names();
  const YAML::Node free = root["free"];
  if (!free || !free.IsSequence() || free.size() == 0) {
    throw InputError(file, "free",
                     "missing or empty; allowed: a list of {name, lo, hi, scale} with name one "
                     "of " +
                         join(names));
  }
  std::set<std::string> seen;
  for (std::size_t i = 0; i < free.size(); ++i) {
    const std::string at = "free[" + std::to_string(i) + "]";
    const YAML::Node e = free[i];
    if (!e.IsMap()) throw InputError(file, at, "not a mapping; allowed: {name, lo, hi, scale}");
    check_keys(e, file, at + ".", {"name", "lo", "hi", "scale"});
    if (!e["name"]) throw InputError(file, at + ".name", "missing; allowed: " + join(names));
    ParamSpec p;
    p.name = e["name"].as<std::string>();
    bool known = false;
    for (const auto& n : names) known |= (n == p.name);
    if (!known) {
      throw InputError(file, at + ".name",
                       "unknown parameter '" + p.name + "'; allowed: " + join(names));
    }
    if (!seen.insert(p.name).second) {
      throw InputError(file, at + ".name",
                       "parameter '" + p.name + "' given twice; allowed: each name once");
    }
    for (const char* k : {"lo", "hi"}) {
      if (!e[k]) {
        throw InputError(file, at + "." + k, "missing; allowed: a finite number (lo < hi)");
      }
    }
    p.lo = read_number(e["lo"], file, at + ".lo");
    p.hi = read_number(e["hi"], file, at + ".hi");
    const std::string scale = e["scale"] ? e["scale"].as<std::string>() : "linear";
    if (scale != "linear" && scale != "log") {
      throw InputError(file, at + ".scale", "'" + scale + "' is not a scale; allowed: linear, log");
    }
    p.log = scale == "log";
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
    s.free.push_back(p);
  }
  if (const YAML::Node w = root["weights"]) {
    if (!w.IsMap()) throw InputError(file, "weights", "not a mapping; allowed: weight: number");
    check_keys(w, file, "weights.",
               {"rms_e_L", "rms_e_A", "effort", "saturation", "divergence_penalty"});
    auto rd = [&](const char* k, double& dst) {
      if (!w[k]) return;
      dst = read_number(w[k], file, std::string("weights.") + k);
      if (dst < 0) {
        throw InputError(file, std::string("weights.") + k, "negative; allowed: a number >= 0");
      }
    };
    rd("rms_e_L", s.weights.rms_e_L);
    rd("rms_e_A", s.weights.rms_e_A);
    rd("effort", s.weights.effort);
    rd("saturation", s.weights.saturation);
    rd("divergence_penalty", s.weights.divergence_penalty);
  }
  if (root["aggregate"]) {
    s.aggregate = root["aggregate"].as<std::string>();
    if (s.aggregate != "mean" && s.aggregate != "worst") {
      throw InputError(file, "aggregate",
                       "'" + s.aggregate + "' is not an aggregate; allowed: mean, worst");
    }
  }
  return s;
}

}  // namespace

std::vector<std::string> free_parameter_names() {
  std::vector<std::string> v;
  for (const auto& g : kGainInfo) v.emplace_back(g.name);
  v.emplace_back("x_g");
  v.emplace_back("z_g");
  return v;
}

SearchSpace parse_space(const std::string& yaml_text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(name, "",
                     std::string("malformed YAML: ") + e.what() + "; allowed: a YAML mapping");
  }
  try {
    return parse(root, name);
  } catch (const YAML::Exception& e) {
    throw InputError(
        name, "", std::string("bad value: ") + e.what() + "; allowed: see the space file format");
  }
}

SearchSpace load_space(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open; allowed: a readable YAML space file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_space(ss.str(), path);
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
