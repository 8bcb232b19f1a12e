#include "auvdx/core/loader.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "auvdx/core/constants.hpp"
#include "auvdx/core/errors.hpp"
#include "auvdx/core/yaml_reader.hpp"

namespace auvdx {

using Reader = YamlReader;
namespace fs = std::filesystem;

namespace {

Vehicle read_vehicle(Reader& r) {
  VehicleParams p;
  p.name = r.string("name", std::string("unnamed vehicle"));
  p.source = r.string("source", std::string());
  std::map<std::string, Reader> sections;
  const auto table = vehicle_param_table();
  for (const ParamInfo& info : table) {
    const std::string sec = info.section;
    if (sec.empty()) {
      const double def = info.member == &VehicleParams::gravity_m_s2 ? 9.81 : 0.0;
      p.*info.member = info.required ? r.number(info.key, info.lo, info.hi)
                                     : r.number(info.key, info.lo, info.hi, def);
      continue;
    }
    auto it = sections.find(sec);
    if (it == sections.end()) {
      bool any_required = false;
      for (const ParamInfo& o : table) any_required |= (sec == o.section && o.required);
      auto c = r.child(sec, !any_required);
      if (!c) {
        for (const ParamInfo& o : table) {
          if (sec == o.section) p.*o.member = 0.0;
        }
        continue;
      }
      it = sections.emplace(sec, *c).first;
    }
    p.*info.member = info.required ? it->second.number(info.key, info.lo, info.hi)
                                   : it->second.number(info.key, info.lo, info.hi, 0.0);
  }
  for (const auto& kv : sections) kv.second.finish();
  r.finish();
  return Vehicle(std::move(p), r.file());
}

GainSet read_gains(Reader& r) {
  GainSet g;
  g.name = r.string("name", std::string("unnamed gain set"));
  g.source = r.string("source", std::string());
  for (std::size_t i = 0; i < kGainInfo.size(); ++i) {
    const GainInfo& info = kGainInfo[i];
    double& dst = gain_ref(g.gains, static_cast<int>(i));
    dst = info.zero_allowed || info.min > 0 ? r.number(info.file_key, info.min, kGainMax, info.def)
                                            : r.positive(info.file_key, kGainMax, info.def);
  }
  r.finish();
  return g;
}

std::string resolve(const std::string& base_dir, const std::string& rel) {
  if (rel.empty()) return rel;
  const fs::path p(rel);
  if (p.is_absolute() || base_dir.empty()) return p.lexically_normal().string();
  return (fs::path(base_dir) / p).lexically_normal().string();
}

Signal read_signal(Reader& r, const std::string& value_key, const std::string& amp_key,
                   bool allow_sinusoids, bool polynomial) {
  Signal s;
  if (polynomial) {
    if (r.has("polynomial"))
      s.polynomial = r.numbers("polynomial", 1, Signal::kMaxPolynomialTerms);
    else
      r.accept("polynomial");
  } else {
    s.polynomial = {r.number(value_key, -1e7, 1e7, 0.0)};
  }
  if (allow_sinusoids) {
    for (Reader& t : r.children("sinusoids", true)) {
      Sinusoid sn;
      sn.amplitude = t.number(amp_key, -1e7, 1e7);
      sn.omega_rad_s = t.number("omega_rad_s", 0.0, 1e4);
      sn.phase_rad = t.number("phase_rad", -1e3, 1e3, 0.0);
      t.finish();
      s.sinusoids.push_back(sn);
    }
  }
  r.finish();
  return s;
}

Disturbance read_disturbance(Reader& r) {
  Disturbance d;
  d.kind = r.choice("kind", {"zero", "constant", "sinusoidal"});
  d.scale = r.number("scale", -1e3, 1e3, 1.0);
  if (d.kind != "zero") {
    static const char* ch[5] = {"u", "v", "w", "q", "r"};
    for (int i = 0; i < 5; ++i) {
      const bool force = i < 3;
      auto c = r.child(ch[i], true);
      if (!c) continue;
      d.channel[i] =
          read_signal(*c, force ? "constant_N" : "constant_N_m",
                      force ? "amplitude_N" : "amplitude_N_m", d.kind == "sinusoidal", false);
    }
  }
  r.finish();
  return d;
}

Trajectory read_trajectory(Reader& r) {
  const std::string kind = r.choice("kind", {"linear", "complex", "terms"});
  Trajectory tr;
  if (kind == "linear") {
    const auto s = r.numbers("start_m", 3, 3);
    const auto v = r.numbers("velocity_m_s", 3, 3);
    tr = Trajectory::linear({s[0], s[1], s[2]}, {v[0], v[1], v[2]});
  } else if (kind == "complex") {
    tr = Trajectory::complex(r.number("forward_speed_m_s", -100, 100),
                             r.number("radius_m", -1e4, 1e4), r.number("omega_rad_s", 0, 100),
                             r.number("heave_rate_m_s", -100, 100));
  } else {
    tr.kind = "terms";
    static const char* ax[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      auto c = r.child(ax[i], true);
      if (c) tr.axis[i] = read_signal(*c, "", "amplitude_m", true, true);
    }
  }
  r.finish();
  return tr;
}

using L = ScenarioLimits;

void read_initial_state(Reader& r, Scenario& sc) {
  if (auto p = r.child("initial_pose", true)) {
    const double P = L::kMaxPosition_m;
    sc.initial_pose << p->number("x_m", -P, P, 0.0), p->number("y_m", -P, P, 0.0),
        p->number("z_m", -P, P, 0.0),
        p->number("theta_rad", -L::kMaxPitch_rad, L::kMaxPitch_rad, 0.0),
        p->number("psi_rad", -kPi, kPi, 0.0);
    p->finish();
  }
  if (auto v = r.child("initial_velocity", true)) {
    const double V = L::kMaxSpeed_m_s, Q = L::kMaxRate_rad_s;
    sc.initial_velocity << v->number("u_m_s", -V, V, 0.0), v->number("v_m_s", -V, V, 0.0),
        v->number("w_m_s", -V, V, 0.0), v->number("q_rad_s", -Q, Q, 0.0),
        v->number("r_rad_s", -Q, Q, 0.0);
    v->finish();
  }
}

void read_cg_override(Reader& r, ScenarioFile& file) {
  auto cg = r.child("centre_of_gravity", true);
  if (!cg) return;
  if (cg->has("x_g_m"))
    file.x_g_m = cg->number("x_g_m", -50, 50);
  else
    cg->accept("x_g_m");
  if (cg->has("z_g_m"))
    file.z_g_m = cg->number("z_g_m", -50, 50);
  else
    cg->accept("z_g_m");
  cg->finish();
}

void read_scenario_disturbance(Reader& r, const std::string& base_dir, Scenario& sc) {
  auto d = r.child("disturbance", true);
  if (!d) return;
  if (!d->has("file")) {
    sc.disturbance = read_disturbance(*d);
    return;
  }
  const std::string f = resolve(base_dir, d->string("file"));
  d->finish();
  if (!fs::exists(f)) {
    d->fail(
        "file",
        "'" + f + "' not found; allowed: a disturbance file path relative to the scenario file");
  }
  sc.disturbance = load_disturbance(f);
}

void read_nominal(Reader& r, NominalSettings& nm) {
  auto n = r.child("nominal_model", true);
  if (!n) return;
  nm.error_W = n->number("error_W", 0.0, 0.95, 0.2);
  nm.rule =
      kNominalRuleNames.parse(n->choice("rule", kNominalRuleNames.names(), std::string("scale")),
                              r.file(), n->key_path("rule"));
  nm.sign = n->number("sign", -1, 1, 1.0);
  if (nm.sign != 1.0 && nm.sign != -1.0) n->fail("sign", "allowed: 1 or -1");
  nm.seed = static_cast<std::uint64_t>(n->number("seed", 0, 4294967295.0, 1.0));
  if (n->has("bound_W")) {
    nm.bound_W = n->number("bound_W", 0.0, 10.0);
  } else {
    n->accept("bound_W");
  }
  nm.cl_model =
      kClModelNames.parse(n->choice("cl_model", kClModelNames.names(), std::string("no_cg")),
                          r.file(), n->key_path("cl_model"));
  // errors: {<vehicle field>: e, …}: per-parameter relative errors p̂ = (1 + e) p.
  if (auto e = n->child("errors", true)) {
    const auto table = vehicle_param_table();
    for (const std::string& k : e->keys()) {
      const ParamInfo* f = find_vehicle_param(k);
      if (f == nullptr || (f->role != ParamRole::kInertial && f->role != ParamRole::kDamping)) {
        std::string allowed;
        for (const ParamInfo& q : table) {
          if (q.role != ParamRole::kInertial && q.role != ParamRole::kDamping) continue;
          allowed += (allowed.empty() ? "" : ", ") + field_key(q);
        }
        e->fail(k, std::string(f == nullptr ? "unknown vehicle field"
                                            : "not an inertial or damping parameter") +
                       "; allowed: the inertial and damping fields (by key or section.key) " +
                       allowed);
      }
      const std::size_t i = static_cast<std::size_t>(f - table.data());
      if (nm.param_error[i])
        e->fail(k, "given twice (by key and section.key); allowed: each field once");
      const double v = e->number(k, -1.0, 1.0);
      NominalSettings::check_error(r.file(), e->key_path(k), v);
      nm.param_error[i] = v;
    }
    e->finish();
  }
  n->finish();
}

void read_divergence(Reader& r, DivergenceBounds& b) {
  auto d = r.child("divergence", true);
  if (!d) return;
  b.max_position_error_m = d->positive("max_position_error_m", 1e7, 100.0);
  b.max_speed_m_s = d->positive("max_speed_m_s", 1e4, 20.0);
  b.max_rate_rad_s = d->positive("max_rate_rad_s", 1e3, 10.0);
  b.max_pitch_rad = d->positive("max_pitch_rad", 1.5, 1.4);
  b.max_command_ratio =
      d->number("max_command_ratio", 1.0, 1e12, DivergenceBounds{}.max_command_ratio);
  d->finish();
}

void read_open_loop(Reader& r, OpenLoopInput& ol) {
  auto o = r.child("open_loop", true);
  if (!o) return;
  if (o->has("table")) {
    ol.table.clear();
    for (Reader& row : o->children("table")) {
      OpenLoopInput::Row rw{row.number("t_s", 0, 1e7), row.number("tau_u_N", -1e8, 1e8, 0.0),
                            row.number("tau_q_N_m", -1e8, 1e8, 0.0),
                            row.number("tau_r_N_m", -1e8, 1e8, 0.0)};
      row.finish();
      if (!ol.table.empty() && rw.t_s <= ol.table.back().t_s) {
        o->fail("table", "rows must have strictly increasing t_s");
      }
      ol.table.push_back(rw);
    }
    if (ol.table.empty()) o->fail("table", "needs at least one row");
    o->accept("tau_u_N");
    o->accept("tau_q_N_m");
    o->accept("tau_r_N_m");
  } else {
    ol.table = {{0.0, o->number("tau_u_N", -1e8, 1e8, 0.0), o->number("tau_q_N_m", -1e8, 1e8, 0.0),
                 o->number("tau_r_N_m", -1e8, 1e8, 0.0)}};
    o->accept("table");
  }
  o->finish();
}

ScenarioFile read_scenario(Reader& r, const std::string& base_dir) {
  ScenarioFile file;
  Scenario& sc = file.scenario;
  sc.file = r.file();
  sc.name = r.string("name", fs::path(r.file()).stem().string());
  sc.description = r.string("description", std::string());
  file.vehicle_file = resolve(base_dir, r.string("vehicle", std::string()));
  file.gains_file = resolve(base_dir, r.string("gains", std::string()));
  file.controller = kControllerNames.parse(
      r.choice("controller", kControllerNames.names(), std::string("qv")), r.file(), "controller");
  sc.duration_s = r.positive("duration_s", L::kMaxDuration_s);
  sc.time_step_s = r.positive("time_step_s", L::kMaxTimeStep_s, 0.05);
  if (sc.time_step_s > sc.duration_s) r.fail("time_step_s", "must not exceed duration_s");
  read_initial_state(r, sc);
  read_cg_override(r, file);
  auto trajectory = r.child("trajectory");
  sc.trajectory = read_trajectory(*trajectory);
  read_scenario_disturbance(r, base_dir, sc);
  read_nominal(r, file.nominal);
  file.actuator_limits = r.boolean("actuator_limits", true);
  file.requirements =
      parse_requirements(r.strings("requirements"), r.file(), r.key_path("requirements"));
  file.anti_windup = r.boolean("anti_windup", false);
  read_divergence(r, sc.divergence);
  read_open_loop(r, sc.open_loop);
  r.finish();
  sc.validate(r.file());
  return file;
}

/// A YAML double-quoted scalar: backslash, quote and control characters escaped.
std::string yaml_quoted(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20) {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string parent_dir(const std::string& path) {
  return fs::path(path).parent_path().string();
}

}  // namespace

Vehicle parse_vehicle(const std::string& text, const std::string& name) {
  Reader r = Reader::from_string(text, name);
  return read_vehicle(r);
}
Vehicle load_vehicle(const std::string& path) {
  Reader r = Reader::from_file(path);
  return read_vehicle(r);
}

GainSet parse_gains(const std::string& text, const std::string& name) {
  Reader r = Reader::from_string(text, name);
  return read_gains(r);
}
GainSet load_gains(const std::string& path) {
  Reader r = Reader::from_file(path);
  return read_gains(r);
}

ScenarioFile parse_scenario(const std::string& text, const std::string& name,
                            const std::string& base_dir) {
  Reader r = Reader::from_string(text, name);
  return read_scenario(r, base_dir);
}
ScenarioFile load_scenario(const std::string& path) {
  Reader r = Reader::from_file(path);
  return read_scenario(r, parent_dir(path));
}

Disturbance load_disturbance(const std::string& path) {
  Reader r = Reader::from_file(path);
  return read_disturbance(r);
}

void save_gains(const GainSet& g, const std::string& path) {
  std::ostringstream os;
  os << std::setprecision(17);
  os << "name: " << yaml_quoted(g.name) << "\n";
  os << "source: " << yaml_quoted(g.source) << "\n";
  for (std::size_t i = 0; i < kGainInfo.size(); ++i) {
    os << kGainInfo[i].file_key << ": " << gain_ref(g.gains, static_cast<int>(i)) << "\n";
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw InputError(path, "", "cannot be written");
    out << os.str();
    if (!out) throw InputError(path, "", "write failed");
  }
  fs::rename(tmp, path);
}

RunSpec make_run(const ScenarioFile& file, const RunOverrides& ov) {
  const Scenario& sc = file.scenario;
  const std::string vfile = ov.vehicle_file.empty() ? file.vehicle_file : ov.vehicle_file;
  if (vfile.empty()) {
    throw InputError(sc.file, "vehicle",
                     "no vehicle given: set 'vehicle' in the scenario or pass --vehicle FILE");
  }
  if (ov.vehicle_file.empty() && !fs::exists(vfile)) {
    throw InputError(
        sc.file, "vehicle",
        "'" + vfile + "' not found; allowed: a vehicle file path relative to the scenario file");
  }
  Vehicle vehicle = load_vehicle(vfile);
  ControllerConfig ctrl;
  ctrl.kind = ov.controller.value_or(file.controller);
  ctrl.nominal = file.nominal;
  ctrl.anti_windup = file.anti_windup;
  const std::string gfile = ov.gains_file.empty() ? file.gains_file : ov.gains_file;
  if (gfile.empty()) {
    if (ctrl.kind != ControllerKind::kOpenLoop) {
      throw InputError(
          sc.file, "gains",
          "no gains given for a closed-loop run: set 'gains' in the scenario or pass --gains FILE");
    }
  } else {
    if (ov.gains_file.empty() && !fs::exists(gfile)) {
      throw InputError(
          sc.file, "gains",
          "'" + gfile + "' not found; allowed: a gains file path relative to the scenario file");
    }
    ctrl.gains = load_gains(gfile);
  }
  // The CG: the vehicle's, unless the scenario overrides it (the error names the scenario).
  if (file.x_g_m || file.z_g_m) {
    vehicle = vehicle.with_cg(file.x_g_m.value_or(vehicle.x_g_m()),
                              file.z_g_m.value_or(vehicle.z_g_m()), sc.file);
  }
  vehicle = vehicle.with_limits_enforced(file.actuator_limits);
  return RunSpec(std::move(vehicle), std::move(ctrl), sc, sc.file);
}

RunSpec load_run(const std::string& scenario_path, const RunOverrides& ov) {
  return make_run(load_scenario(scenario_path), ov);
}

}  // namespace auvdx
