// Coupling sweeps: grid parsing, parameter binding by name, running in parallel with TBB,
// checkpointing and resuming, envelopes. See sweep.hpp for the grid and envelope definitions.
#include "auvdx/studies/sweep.hpp"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/progress.hpp"

#if __has_include("auvdx/tuning/tuner.hpp")
#include "auvdx/tuning/space.hpp"
#include "auvdx/tuning/tuner.hpp"
#define AUVDX_SWEEP_HAS_TUNING 1
#else
#define AUVDX_SWEEP_HAS_TUNING 0
#endif

namespace auvdx::studies {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------------------
// Ranges, parameters, thresholds

std::string fmt_exact(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

namespace {

bool parse_double(const std::string& s, double* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

}  // namespace

std::vector<double> parse_range(const std::string& spec, const std::string& what) {
  const std::string allowed = "allowed: a:b:n (n ≥ 1 evenly spaced values from a to b) or a";
  const std::vector<std::string> parts = split(spec, ':');
  double a = 0, b = 0;
  if (parts.size() == 1) {
    if (!parse_double(parts[0], &a)) {
      throw InputError(what, spec, "'" + parts[0] + "' is not a finite number; " + allowed);
    }
    return {a};
  }
  if (parts.size() != 3) {
    throw InputError(what, spec, "expected 3 fields separated by ':'; " + allowed);
  }
  if (!parse_double(parts[0], &a))
    throw InputError(what, spec, "start '" + parts[0] + "' is not a finite number; " + allowed);
  if (!parse_double(parts[1], &b))
    throw InputError(what, spec, "end '" + parts[1] + "' is not a finite number; " + allowed);
  char* end = nullptr;
  const long n = std::strtol(parts[2].c_str(), &end, 10);
  if (parts[2].empty() || end != parts[2].c_str() + parts[2].size() || n < 1 || n > 100000) {
    throw InputError(what, spec,
                     "count '" + parts[2] + "' is not an integer in [1, 100000]; " + allowed);
  }
  if (n == 1) {
    if (a != b) throw InputError(what, spec, "n = 1 needs a = b; " + allowed);
    return {a};
  }
  if (!(b > a)) throw InputError(what, spec, "needs a < b; " + allowed);
  std::vector<double> v(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) v[i] = a + (b - a) * static_cast<double>(i) / (n - 1);
  v.back() = b;
  return v;
}

Parameter bind_param(const std::string& name) {
  Parameter p = resolve_parameter(name, "--param");
  if (p.kind == ParamKind::kCgX || p.kind == ParamKind::kCgZ) {
    if (name != "x_g" && name != "z_g") {
      throw InputError("--param", name, "the CG offset is swept with --xg and --zg, not --param");
    }
  }
  return p;
}

namespace {
void check_axis_values(const Axis& a) {
  for (double v : a.values) {
    if (v < a.param.lo || v > a.param.hi) {
      throw InputError(a.param.name, a.spec,
                       "value " + fmt_num(v, 6) + " is outside the allowed range [" +
                           fmt_num(a.param.lo, 6) + ", " + fmt_num(a.param.hi, 6) + "]" +
                           (a.param.unit.empty() ? "" : " " + a.param.unit));
    }
  }
}
}  // namespace

Axis parse_param_axis(const std::string& arg) {
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("--param", arg, "expected NAME=a:b:n (e.g. W=0:0.4:5)");
  }
  Axis a;
  a.param = bind_param(arg.substr(0, eq));
  if (a.param.kind == ParamKind::kCgX || a.param.kind == ParamKind::kCgZ) {
    throw InputError("--param", arg, "the CG offset is swept with --xg and --zg, not --param");
  }
  a.spec = arg.substr(eq + 1);
  a.values = parse_range(a.spec, "--param " + a.param.name);
  check_axis_values(a);
  return a;
}

Axis make_cg_axis(const std::string& name, const std::string& spec) {
  Axis a;
  a.param = bind_param(name);
  a.spec = spec;
  a.values = parse_range(spec, name == "x_g" ? "--xg" : "--zg");
  check_axis_values(a);
  return a;
}

Threshold parse_threshold(const std::string& arg) {
  const std::size_t eq = arg.find('=');
  Threshold t;
  if (eq == std::string::npos) {
    throw InputError("--threshold", arg, "expected INDEX=VALUE (e.g. RMS_e_L=1.5)");
  }
  t.index = arg.substr(0, eq);
  const std::vector<std::string> names = Indices::names();
  if (std::find(names.begin(), names.end(), t.index) == names.end()) {
    throw InputError("--threshold", arg,
                     "unknown index '" + t.index + "'; allowed: " + join(names, ", "));
  }
  if (!parse_double(arg.substr(eq + 1), &t.value)) {
    throw InputError("--threshold", arg, "value '" + arg.substr(eq + 1) + "' is not a number");
  }
  return t;
}

// ---------------------------------------------------------------------------------------
// Grid and envelope

std::vector<std::size_t> grid_dims(const std::vector<Axis>& axes) {
  std::vector<std::size_t> d;
  for (const Axis& a : axes) d.push_back(a.values.size());
  return d;
}

std::size_t grid_size(const std::vector<std::size_t>& dims) {
  std::size_t n = 1;
  for (std::size_t d : dims) n *= d;
  return n;
}

std::vector<std::size_t> point_coords(const std::vector<std::size_t>& dims, std::size_t point) {
  std::vector<std::size_t> c(dims.size());
  for (std::size_t k = dims.size(); k-- > 0;) {
    c[k] = point % dims[k];
    point /= dims[k];
  }
  return c;
}

std::size_t point_index(const std::vector<std::size_t>& dims,
                        const std::vector<std::size_t>& coords) {
  std::size_t p = 0;
  for (std::size_t k = 0; k < dims.size(); ++k) p = p * dims[k] + coords[k];
  return p;
}

const char* to_string(RowStatus s) {
  switch (s) {
    case RowStatus::kOk:
      return "ok";
    case RowStatus::kDiverged:
      return "diverged";
    case RowStatus::kInfeasible:
      return "infeasible";
  }
  return "?";
}

RowStatus parse_row_status(const std::string& s, const std::string& file) {
  if (s == "ok") return RowStatus::kOk;
  if (s == "diverged") return RowStatus::kDiverged;
  if (s == "infeasible") return RowStatus::kInfeasible;
  throw InputError(file, "status", "'" + s + "'; allowed: ok, diverged, infeasible");
}

Envelope compute_envelope(const std::vector<std::size_t>& dims, const std::vector<char>& meets) {
  const std::size_t n = grid_size(dims);
  if (meets.size() != n) throw std::invalid_argument("compute_envelope: mask size != grid size");
  Envelope e;
  e.inside.assign(n, 0);
  e.boundary.assign(n, 0);
  for (std::size_t p = 0; p < n; ++p) {
    if (!meets[p]) continue;
    e.inside[p] = 1;
    ++e.count;
    std::vector<std::size_t> c = point_coords(dims, p);
    bool edge = false;
    for (std::size_t k = 0; k < dims.size() && !edge; ++k) {
      for (int step : {-1, 1}) {
        if ((step < 0 && c[k] == 0) || (step > 0 && c[k] + 1 >= dims[k])) continue;
        std::vector<std::size_t> nb = c;
        nb[k] = step < 0 ? c[k] - 1 : c[k] + 1;
        if (!meets[point_index(dims, nb)]) {
          edge = true;
          break;
        }
      }
    }
    e.boundary[p] = edge ? 1 : 0;
  }
  e.fraction = n ? static_cast<double>(e.count) / static_cast<double>(n) : 0.0;
  return e;
}

bool meets_threshold(const RowResult& r, std::size_t index_pos, const Threshold& t) {
  return r.status == RowStatus::kOk && index_pos < r.indices.size() &&
         r.indices[index_pos] <= t.value;
}

// ---------------------------------------------------------------------------------------
// Setups and one row

bool retune_available() {
  return AUVDX_SWEEP_HAS_TUNING != 0;
}

SweepInputs load_inputs(const SweepConfig& cfg) {
  if (cfg.gains_files.size() > 1 && cfg.gains_files.size() != cfg.controllers.size()) {
    throw InputError("--gains", "",
                     "give one gains file for all controllers or one per controller");
  }
  SweepInputs in;
  in.scenario = load_scenario(cfg.scenario_file);
  for (std::size_t c = 0; c < cfg.controllers.size(); ++c) {
    RunOverrides ov;
    ov.controller = cfg.controllers[c];
    ov.no_limits = cfg.no_limits;
    if (!cfg.gains_files.empty())
      ov.gains_file = cfg.gains_files[cfg.gains_files.size() == 1 ? 0 : c];
    in.base.push_back(make_run(in.scenario, ov));
  }
  std::vector<Parameter> params;
  for (const Axis& a : cfg.axes) params.push_back(a.param);
  in.binding = Binding(std::move(params));
  if (cfg.retune) {
#if AUVDX_SWEEP_HAS_TUNING
    auto space = std::make_shared<tuning::SearchSpace>(tuning::load_space(cfg.retune->space_file));
    for (const tuning::ParamSpec& p : space->free) {
      if (p.name == "x_g" || p.name == "z_g") {
        throw InputError(cfg.retune->space_file, p.name,
                         "the space frees the CG offset, but a sweep sets x_g and z_g at each "
                         "grid point; remove x_g/z_g from the space's free parameters");
      }
    }
    if (space->free.empty())
      throw InputError(cfg.retune->space_file, "free", "no free parameter to retune");
    in.space = std::move(space);
#else
    throw InputError("--retune", cfg.retune->space_file, "this build has no tuning library");
#endif
  }
  return in;
}

namespace {

RowResult score(const RunSpec& s) {
  RowResult r;
  const RunResult rr = run(s, false);
  r.status = rr.status.diverged ? RowStatus::kDiverged : RowStatus::kOk;
  r.diverged_at_s = rr.status.diverged ? rr.status.diverged_at_s : 0.0;
  r.reason = rr.status.diverged ? rr.status.reason : "";
  for (const auto& kv : rr.indices.named()) r.indices.push_back(kv.second);
  return r;
}

#if AUVDX_SWEEP_HAS_TUNING
/// Tunes the point's gains (one case: this point's setup, started from the base gains), then
/// scores the tuned gains with the same run as an untuned point.
RowResult retune_and_score(const RunSpec& s, const tuning::SearchSpace& space,
                           const RetuneSettings& rs) {
  tuning::TuneOptions opt;
  opt.method = rs.method;
  opt.budget = rs.budget;
  opt.seed = rs.seed;
  opt.jobs = 1;
  opt.show_progress = false;
  const tuning::TuneResult tr = tuning::tune({s}, space, opt);
  RowResult r = score(*tr.tuned);
  r.tuned = true;
  for (std::size_t i = 0; i < kGainInfo.size(); ++i)
    r.tuned_gains.push_back(gain_ref(tr.gains.gains, static_cast<int>(i)));
  r.tune_start_cost = tr.start_cost;
  r.tune_final_cost = tr.final_cost;
  r.tune_evaluations = tr.evaluations;
  r.tune_termination = tr.termination;
  return r;
}
#endif

}  // namespace

RowResult run_row(const SweepConfig& cfg, const SweepInputs& in, std::size_t row) {
  const std::size_t nc = cfg.controllers.size();
  const std::vector<std::size_t> dims = grid_dims(cfg.axes);
  const std::vector<std::size_t> c = point_coords(dims, row / nc);
  std::vector<double> values(cfg.axes.size());
  for (std::size_t k = 0; k < cfg.axes.size(); ++k) values[k] = cfg.axes[k].values[c[k]];
  std::optional<RunSpec> s;
  try {
    s = in.binding.apply(in.base[row % nc], values, "grid point");
  } catch (const InputError& e) {
    RowResult r;
    r.status = RowStatus::kInfeasible;
    r.reason = e.key() + ": " + e.problem();
    return r;
  }
  if (cfg.retune) {
#if AUVDX_SWEEP_HAS_TUNING
    return retune_and_score(*s, *in.space, *cfg.retune);
#else
    throw InputError("--retune", cfg.retune->space_file, "this build has no tuning library");
#endif
  }
  return score(*s);
}

// ---------------------------------------------------------------------------------------
// Fingerprint and checkpoint

namespace {

std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = 1469598103934665603ULL) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ULL;
  }
  return h;
}

std::string hex64(std::uint64_t h) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string file_hash(const std::string& path) {
  if (path.empty()) return "";
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  return hex64(fnv1a(s.data(), s.size()));
}

const char* ctrl_name(ControllerKind k) {
  return to_string(k);
}

json fingerprint(const SweepConfig& cfg, const SweepInputs& inputs) {
  const std::vector<RunSpec>& base = inputs.base;
  json j;
  j["format"] = "auvdx-sweep-1";
  json in;
  in["scenario"] = file_hash(cfg.scenario_file);
  in["vehicle"] = file_hash(inputs.scenario.vehicle_file);
  // The disturbance file is referenced from the scenario; its resolved f(t) is fingerprinted
  // by sampling it (bit patterns) over the run.
  {
    std::uint64_t h = 1469598103934665603ULL;
    const Scenario& sc = base.front().scenario();
    for (int k = 0; k <= 96; ++k) {
      const Vec5d f = sc.disturbance.eval(sc.duration_s * k / 96.0);
      h = fnv1a(f.data(), sizeof(double) * 5, h);
    }
    in["disturbance_samples"] = hex64(h);
  }
  json gains = json::object();
  for (std::size_t c = 0; c < cfg.controllers.size(); ++c) {
    std::string gfile = cfg.gains_files.empty()
                            ? inputs.scenario.gains_file
                            : cfg.gains_files[cfg.gains_files.size() == 1 ? 0 : c];
    gains[ctrl_name(cfg.controllers[c])] = file_hash(gfile);
  }
  in["gains"] = gains;
  if (cfg.retune) in["retune_space"] = file_hash(cfg.retune->space_file);
  j["input_file_hashes"] = in;
  json axes = json::array();
  for (const Axis& a : cfg.axes) axes.push_back({{"name", a.param.name}, {"range", a.spec}});
  j["axes"] = axes;
  json ctrls = json::array();
  for (ControllerKind k : cfg.controllers) ctrls.push_back(ctrl_name(k));
  j["controllers"] = ctrls;
  j["threshold"] = cfg.threshold.index + "=" + fmt_exact(cfg.threshold.value);
  j["no_limits"] = cfg.no_limits;
  if (cfg.retune) {
    j["retune"] = {
        {"budget", cfg.retune->budget}, {"method", cfg.retune->method}, {"seed", cfg.retune->seed}};
  } else {
    j["retune"] = nullptr;
  }
  return j;
}

std::string describe_difference(const json& old_fp, const json& new_fp) {
  std::vector<std::string> diffs;
  for (const auto& [key, val] : new_fp.items()) {
    if (!old_fp.contains(key)) {
      diffs.push_back(key + " (missing in DIR)");
    } else if (old_fp[key] != val) {
      if (val.is_object()) {
        for (const auto& [k2, v2] : val.items()) {
          if (!old_fp[key].contains(k2) || old_fp[key][k2] != v2) {
            diffs.push_back(key + "." + k2 + " (was " +
                            (old_fp[key].contains(k2) ? old_fp[key][k2].dump() : "absent") +
                            ", now " + v2.dump() + ")");
          }
        }
        if (diffs.empty()) diffs.push_back(key);
      } else {
        diffs.push_back(key + " (was " + old_fp[key].dump() + ", now " + val.dump() + ")");
      }
    }
  }
  return diffs.empty() ? "format" : join(diffs, "; ");
}

json row_to_json(std::size_t row, const RowResult& r) {
  json j;
  j["row"] = row;
  j["status"] = to_string(r.status);
  j["diverged_at_s"] = r.diverged_at_s;
  j["reason"] = r.reason;
  j["indices"] = r.indices;
  if (r.tuned) {
    j["tuned_gains"] = r.tuned_gains;
    j["tune_start_cost"] = finite_or_null(r.tune_start_cost);
    j["tune_final_cost"] = finite_or_null(r.tune_final_cost);
    j["tune_evaluations"] = r.tune_evaluations;
    j["tune_termination"] = r.tune_termination;
  }
  return j;
}

// Throws on any malformed line (the caller treats the line as torn and drops it).
RowResult row_from_json(const json& j, std::size_t n_indices) {
  RowResult r;
  r.status = parse_row_status(j.at("status").get<std::string>(), "checkpoint.jsonl");
  r.diverged_at_s = j.at("diverged_at_s").get<double>();
  r.reason = j.at("reason").get<std::string>();
  r.indices = j.at("indices").get<std::vector<double>>();
  if (r.status != RowStatus::kInfeasible && r.indices.size() != n_indices)
    throw std::runtime_error("indices size");
  if (j.contains("tuned_gains")) {
    r.tuned = true;
    r.tuned_gains = j.at("tuned_gains").get<std::vector<double>>();
    auto num = [&](const char* k) { return j.at(k).is_null() ? NAN : j.at(k).get<double>(); };
    r.tune_start_cost = num("tune_start_cost");
    r.tune_final_cost = num("tune_final_cost");
    r.tune_evaluations = j.at("tune_evaluations").get<long>();
    r.tune_termination = j.at("tune_termination").get<std::string>();
  }
  return r;
}

std::string csv_quote(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"') out += '"';
    out += ch == '\n' ? ' ' : ch;
  }
  return out + "\"";
}

}  // namespace

std::string sweep_fingerprint_json(const SweepConfig& cfg) {
  return fingerprint(cfg, load_inputs(cfg)).dump(2);
}

std::string sweep_csv(const SweepConfig& cfg, const std::vector<RowResult>& rows) {
  const std::vector<std::size_t> dims = grid_dims(cfg.axes);
  const std::size_t nc = cfg.controllers.size();
  const std::vector<std::string> names = Indices::names();
  const bool tuned = cfg.retune.has_value();
  std::string out = "point";
  for (const Axis& a : cfg.axes) (out += ',') += a.param.name;
  out += ",controller,status,diverged_at_s";
  for (const std::string& n : names) (out += ',') += n;
  if (tuned) {
    out += ",tune_start_cost,tune_final_cost,tune_evaluations,tune_termination";
    for (const auto& g : kGainInfo) out += std::string(",gain_") + g.name;
  }
  out += ",reason\n";
  for (std::size_t row = 0; row < rows.size(); ++row) {
    const RowResult& r = rows[row];
    const std::size_t p = row / nc;
    const std::vector<std::size_t> c = point_coords(dims, p);
    out += std::to_string(p);
    for (std::size_t k = 0; k < cfg.axes.size(); ++k)
      (out += ',') += fmt_exact(cfg.axes[k].values[c[k]]);
    (((out += ',') += ctrl_name(cfg.controllers[row % nc])) += ',') += to_string(r.status);
    out += ',';
    if (r.status == RowStatus::kDiverged) out += fmt_exact(r.diverged_at_s);
    for (std::size_t i = 0; i < names.size(); ++i) {
      out += ",";
      if (i < r.indices.size()) out += fmt_exact(r.indices[i]);
    }
    if (tuned) {
      out += ",";
      if (r.tuned) {
        out += fmt_exact(r.tune_start_cost);
        (out += ',') += fmt_exact(r.tune_final_cost);
        (out += ',') += std::to_string(r.tune_evaluations);
        (out += ',') += csv_quote(r.tune_termination);
      } else {
        out += ",,";
      }
      for (std::size_t i = 0; i < kGainInfo.size(); ++i) {
        out += ",";
        if (i < r.tuned_gains.size()) out += fmt_exact(r.tuned_gains[i]);
      }
    }
    ((out += ',') += csv_quote(r.reason)) += '\n';
  }
  return out;
}

namespace {

json summary(const SweepConfig& cfg, const std::vector<RowResult>& rows,
             const std::vector<Envelope>& env) {
  const std::vector<std::size_t> dims = grid_dims(cfg.axes);
  const std::size_t nc = cfg.controllers.size();
  const std::size_t np = grid_size(dims);
  json j;
  j["format"] = "auvdx-sweep-1";
  j["scenario"] = cfg.scenario_file;
  j["no_limits"] = cfg.no_limits;
  j["retune"] = cfg.retune ? json{{"space", cfg.retune->space_file},
                                  {"budget", cfg.retune->budget},
                                  {"method", cfg.retune->method},
                                  {"seed", cfg.retune->seed}}
                           : json(nullptr);
  json axes = json::array();
  for (const Axis& a : cfg.axes)
    axes.push_back(
        {{"name", a.param.name}, {"range", a.spec}, {"unit", a.param.unit}, {"values", a.values}});
  j["axes"] = axes;
  j["points"] = np;
  j["threshold"] = {{"index", cfg.threshold.index}, {"value", cfg.threshold.value}};
  j["envelope_definition"] =
      "points with status ok and " + cfg.threshold.index + " <= " + fmt_exact(cfg.threshold.value) +
      "; boundary: envelope points with a grid neighbour (one step along any axis) outside it";
  json per = json::object();
  for (std::size_t c = 0; c < nc; ++c) {
    long ok = 0, diverged = 0, infeasible = 0;
    for (std::size_t p = 0; p < np; ++p) {
      switch (rows[p * nc + c].status) {
        case RowStatus::kOk:
          ++ok;
          break;
        case RowStatus::kDiverged:
          ++diverged;
          break;
        case RowStatus::kInfeasible:
          ++infeasible;
          break;
      }
    }
    json boundary = json::array();
    for (std::size_t p = 0; p < np; ++p)
      if (env[c].boundary[p]) boundary.push_back(p);
    per[ctrl_name(cfg.controllers[c])] = {{"ok", ok},
                                          {"diverged", diverged},
                                          {"infeasible", infeasible},
                                          {"envelope_points", env[c].count},
                                          {"envelope_fraction", env[c].fraction},
                                          {"boundary_points", boundary}};
  }
  j["controllers"] = per;
  return j;
}

std::string envelope_csv(const SweepConfig& cfg, const Envelope& e) {
  const std::vector<std::size_t> dims = grid_dims(cfg.axes);
  std::string out = "point";
  for (const Axis& a : cfg.axes) (out += ',') += a.param.name;
  out += ",in_envelope,boundary\n";
  for (std::size_t p = 0; p < e.inside.size(); ++p) {
    const std::vector<std::size_t> c = point_coords(dims, p);
    out += std::to_string(p);
    for (std::size_t k = 0; k < cfg.axes.size(); ++k)
      (out += ',') += fmt_exact(cfg.axes[k].values[c[k]]);
    out += e.inside[p] ? ",1" : ",0";
    out += e.boundary[p] ? ",1\n" : ",0\n";
  }
  return out;
}

}  // namespace

SweepOutcome run_sweep(const SweepConfig& cfg, const SweepRunOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (cfg.controllers.empty()) throw InputError("--controllers", "", "no controller given");
  if (cfg.axes.size() < 2) throw std::invalid_argument("run_sweep: axes must start with x_g, z_g");
  if (cfg.retune && !retune_available())
    throw InputError("--retune", cfg.retune->space_file, "this build has no tuning library");
  const SweepInputs inputs = load_inputs(cfg);
  const std::vector<std::string> names = Indices::names();
  const auto index_it = std::find(names.begin(), names.end(), cfg.threshold.index);
  if (index_it == names.end())
    throw InputError("--threshold", cfg.threshold.index,
                     "unknown index; allowed: " + join(names, ", "));
  const std::size_t index_pos = static_cast<std::size_t>(index_it - names.begin());

  const std::vector<std::size_t> dims = grid_dims(cfg.axes);
  const std::size_t np = grid_size(dims), nc = cfg.controllers.size(), nrows = np * nc;
  SweepOutcome out;
  out.rows_total = nrows;

  // Fingerprint: refuse a DIR that holds a different sweep.
  ensure_output_dir(opt.out_dir);
  const std::string cmd_path = opt.out_dir + "/command.json";
  const std::string ck_path = opt.out_dir + "/checkpoint.jsonl";
  const json fp = fingerprint(cfg, inputs);
  if (fs::exists(cmd_path)) {
    json old;
    try {
      std::ifstream in(cmd_path);
      old = json::parse(in);
    } catch (const std::exception&) {
      throw InputError(cmd_path, "", "is not a sweep fingerprint; use another --out DIR");
    }
    if (old != fp) {
      throw InputError(
          opt.out_dir, "command.json",
          "this directory holds a different sweep; differs in: " + describe_difference(old, fp) +
              ". Use another --out DIR, or delete DIR to start over");
    }
  } else {
    if (fs::exists(ck_path)) fs::remove(ck_path);
    write_file_atomic(cmd_path, fp.dump(2) + "\n");
  }

  // Resume: read finished rows; drop a torn or malformed line (e.g. kill -9 mid-write).
  std::vector<RowResult> rows(nrows);
  std::vector<char> done(nrows, 0);
  std::string valid_lines;
  if (fs::exists(ck_path)) {
    std::ifstream in(ck_path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    std::size_t start = 0;
    while (start < text.size()) {
      const std::size_t nl = text.find('\n', start);
      if (nl == std::string::npos) break;  // torn last line: no newline
      const std::string line = text.substr(start, nl - start);
      start = nl + 1;
      try {
        const json j = json::parse(line);
        const std::size_t row = j.at("row").get<std::size_t>();
        if (row >= nrows || done[row]) continue;
        rows[row] = row_from_json(j, names.size());
        done[row] = 1;
        ++out.rows_resumed;
        valid_lines += line + "\n";
      } catch (const std::exception&) {
        continue;
      }
    }
    write_file_atomic(ck_path, valid_lines);
  }

  // The grid rows are the points of one study on the engine: results by row, appended to
  // the checkpoint as they finish (the engine serialises on_result).
  std::vector<std::optional<RowResult>> stored(nrows);
  for (std::size_t r = 0; r < nrows; ++r) {
    if (done[r]) stored[r] = std::move(rows[r]);
  }
  const std::size_t pending = nrows - out.rows_resumed;
  if (pending > 0) {
    std::ofstream ck(ck_path, std::ios::binary | std::ios::app);
    if (!ck) throw InputError(ck_path, "", "cannot be opened for appending");
    std::optional<Progress> progress;  // stderr, with the time left (on a terminal)
    if (opt.show_progress) progress.emplace("sweep", static_cast<long>(pending));
    if (opt.show_progress) {
      std::fprintf(stderr,
                   "sweep: %zu points x %zu controllers = %zu runs; %zu resumed, %zu to run\n", np,
                   nc, nrows, out.rows_resumed, pending);
    }
    Study<RowResult> study;
    study.size = nrows;
    study.evaluate = [&](std::size_t row) { return run_row(cfg, inputs, row); };
    study.on_result = [&](std::size_t row, const RowResult& r) {
      ck << row_to_json(row, r).dump() << "\n";
      ck.flush();
      if (progress) progress->advance();
      if (opt.on_row_done) opt.on_row_done(row);
    };
    study.encode = [](const RowResult& r) { return row_to_json(0, r).dump(); };
    study.decode = [&](const std::string& t) {
      return row_from_json(json::parse(t), names.size());
    };
    EngineOptions eo;
    eo.jobs = opt.jobs;
    eo.stop = opt.stop;
    eo.max_points = opt.max_points;
    const EngineOutcome eout = run_study(study, stored, eo);
    if (progress) progress->finish();
    out.rows_computed = eout.computed;
    out.interrupted_by_signal = eout.stopped;
  }
  for (std::size_t r = 0; r < nrows; ++r) {
    done[r] = stored[r].has_value();
    if (done[r]) rows[r] = std::move(*stored[r]);
  }

  out.complete = std::all_of(done.begin(), done.end(), [](char d) { return d != 0; });
  if (out.complete) {
    std::vector<Envelope> env;
    for (std::size_t c = 0; c < nc; ++c) {
      std::vector<char> meets(np);
      for (std::size_t p = 0; p < np; ++p)
        meets[p] = meets_threshold(rows[p * nc + c], index_pos, cfg.threshold);
      env.push_back(compute_envelope(dims, meets));
    }
    write_file_atomic(opt.out_dir + "/sweep.csv", sweep_csv(cfg, rows));
    for (std::size_t c = 0; c < nc; ++c)
      write_file_atomic(opt.out_dir + "/envelope-" + ctrl_name(cfg.controllers[c]) + ".csv",
                        envelope_csv(cfg, env[c]));
    write_file_atomic(opt.out_dir + "/summary.json", summary(cfg, rows, env).dump(2) + "\n");
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace auvdx::studies
