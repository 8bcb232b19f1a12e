#include "auvdx/studies/output.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <optional>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/studies/common/checks.hpp"
#include "auvdx/studies/study.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;

void ensure_output_dir(const std::string& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw InputError(dir, "--out", "exists and is not a directory; allowed: a directory path");
  }
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir, "--out", "cannot create the directory: " + ec.message());
}

void write_file_atomic(const std::string& path, const std::string& content) {
  const fs::path p(path);
  if (p.has_parent_path()) ensure_output_dir(p.parent_path().string());
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path, "", "cannot be written");
    out << content;
    out.flush();
    if (!out) {
      // A full disk or a file-size limit is a failed run (exit 1), not bad input.
      const std::string why = errno != 0 ? std::strerror(errno) : "is the disk full?";
      std::remove(tmp.c_str());
      throw std::runtime_error(path + ": write failed (" + why + ")");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot be renamed into place: " + ec.message());
  }
}

nlohmann::json finite_or_null(double x) {
  if (std::isfinite(x)) return x;
  return nullptr;
}

nlohmann::json indices_json(const Indices& ix) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : ix.named()) j[k] = finite_or_null(v);
  return j;
}

nlohmann::json summary_json(const RunSpec& s, const RunResult& r) {
  nlohmann::json j;
  j["status"] = r.status.diverged ? "diverged" : "ok";
  j["diverged_at_s"] = r.status.diverged ? nlohmann::json(r.status.diverged_at_s) : nullptr;
  if (r.status.diverged) j["divergence_reason"] = r.status.reason;
  j["scenario"] = s.scenario().name;
  j["scenario_file"] = s.scenario().file;
  j["vehicle"] = s.vehicle().name();
  j["gains"] = s.controller().gains.name;
  j["controller"] = kControllerNames.name(s.controller().kind);
  j["x_g_m"] = s.vehicle().x_g_m();
  j["z_g_m"] = s.vehicle().z_g_m();
  j["actuator_limits"] = s.vehicle().limits_enforced();
  j["anti_windup"] = s.controller().anti_windup;
  j["nominal_error_W"] = s.controller().nominal.error_W;
  j["duration_s"] = s.scenario().duration_s;
  j["time_step_s"] = s.scenario().time_step_s;
  j["end_time_s"] = r.status.end_time_s;
  j["samples"] = r.indices.samples;
  j["indices"] = indices_json(r.indices);
  nlohmann::json st = nlohmann::json::object();
  for (int i = 0; i < 5; ++i) {
    st[kErrorNames[i]] = r.indices.settling_s[i] ? nlohmann::json(*r.indices.settling_s[i])
                                                 : nlohmann::json(nullptr);
  }
  j["settling_time_s"] = st;
  return j;
}

const std::vector<std::string>& timeseries_columns() {
  static const std::vector<std::string> cols = split(
      "t_s,x_m,y_m,z_m,theta_rad,psi_rad,u_m_s,v_m_s,w_m_s,q_rad_s,r_rad_s,"
      "zeta1_m_s,zeta2_m_s,zeta3_m_s,zeta4_rad_s,zeta5_rad_s,"
      "x_e_m,y_e_m,z_e_m,theta_e_rad,psi_e_rad,mu_du_m_s,mu_dq_rad_s,mu_dr_rad_s,"
      "tau_u_cmd_N,tau_q_cmd_N_m,tau_r_cmd_N_m,tau_u_N,tau_q_N_m,tau_r_N_m,"
      "S1_m_s,S2_rad_s,S3_rad_s,fhat_u_N,fhat_zeta4_N_m,fhat_zeta5_N_m,K_J,"
      "x_d_m,y_d_m,z_d_m,theta_d_rad,psi_d_rad",
      ',');
  return cols;
}

std::size_t column_number(const std::vector<std::string>& header, const std::string& name) {
  const auto it = std::find(header.begin(), header.end(), name);
  AUVDX_ASSERT(it != header.end(), "a figure names a column its data file does not have");
  return static_cast<std::size_t>(it - header.begin()) + 1;
}

void write_timeseries_csv(std::ostream& os, const std::vector<Sample<double>>& samples) {
  os << std::setprecision(10);
  os << join(timeseries_columns(), ",") << '\n';
  for (const Sample<double>& s : samples) {
    os << s.t;
    for (int i = 0; i < 5; ++i) os << ',' << s.eta[i];
    for (int i = 0; i < 5; ++i) os << ',' << s.nu[i];
    for (int i = 0; i < 5; ++i) os << ',' << s.zeta[i];
    for (int i = 0; i < 5; ++i) os << ',' << s.error[i];
    for (int i = 0; i < 3; ++i) os << ',' << s.mu[i];
    for (int i = 0; i < 3; ++i) os << ',' << s.tau_cmd[i];
    for (int i = 0; i < 3; ++i) os << ',' << s.tau[i];
    for (int i = 0; i < 3; ++i) os << ',' << s.S[i];
    for (int i = 0; i < 3; ++i) os << ',' << s.f_hat[i];
    os << ',' << s.kinetic_energy;
    for (int i = 0; i < 3; ++i) os << ',' << s.p_d[i];
    os << ',' << s.theta_d << ',' << s.psi_d << '\n';
  }
}

std::string timeseries_csv(const std::vector<Sample<double>>& samples) {
  std::ostringstream os;
  write_timeseries_csv(os, samples);
  return os.str();
}

void stage_timeseries_csv(OutputSet& set, const std::string& name,
                          const std::vector<Sample<double>>& samples) {
  const std::string path = set.staged_path(name);
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    write_timeseries_csv(out, samples);
    out.flush();
    if (!out) {
      throw std::runtime_error(path + ": write failed (disk full?); nothing in " + set.dir() +
                               " was changed");
    }
  }
  set.add_existing(name);
}

namespace {

/// The JSON path of the first string in `j` that is not valid UTF-8 ("" if none).
std::optional<std::string> bad_string(const nlohmann::json& j, const std::string& at) {
  if (j.is_string()) {
    if (!valid_utf8(j.get_ref<const std::string&>())) return at;
    return std::nullopt;
  }
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      if (!valid_utf8(k)) return at + (at.empty() ? "" : ".") + "<key>";
      if (auto b = bad_string(v, at + (at.empty() ? "" : ".") + k)) return b;
    }
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (auto b = bad_string(j[i], at + "[" + std::to_string(i) + "]")) return b;
    }
  }
  return std::nullopt;
}

}  // namespace

std::string json_text(const nlohmann::json& j, const std::string& what) {
  if (auto b = bad_string(j, "")) {
    throw InputError(what, *b, "holds text that is not valid UTF-8; allowed: UTF-8 text");
  }
  return j.dump(2) + "\n";
}

std::string fmt_num(double x, int significant) {
  if (!std::isfinite(x)) return "—";
  std::ostringstream os;
  const double a = std::abs(x);
  if (a != 0 && (a >= 1e6 || a < 1e-3)) {
    os << std::scientific << std::setprecision(significant - 1) << x;
  } else if (a >= std::pow(10.0, significant - 1)) {
    os << std::fixed << std::setprecision(0) << x;
  } else {
    const int digits =
        a == 0 ? significant - 1
               : std::max(0, significant - 1 - static_cast<int>(std::floor(std::log10(a))));
    os << std::fixed << std::setprecision(digits) << x;
  }
  return os.str();
}

std::string run_table(const RunSpec& s, const RunResult& r) {
  std::ostringstream os;
  os << s.scenario().name << "  [" << kControllerNames.name(s.controller().kind)
     << ", x_g = " << s.vehicle().x_g_m() << " m, z_g = " << s.vehicle().z_g_m() << " m, limits "
     << (s.vehicle().limits_enforced() ? "on" : "off") << "]\n";
  if (r.status.diverged) {
    os << "status: diverged at t = " << r.status.diverged_at_s << " s (" << r.status.reason
       << "); indices over the run until then\n";
  } else {
    os << "status: ok (" << r.indices.samples << " samples)";
    const std::string w =
        saturation_warning(outcome_of(r), s.scenario().duration_s, s.vehicle().limits_enforced());
    os << (w.empty() ? "" : "; warning: " + w) << "\n";
  }
  const Indices& ix = r.indices;
  os << std::left << std::setw(10) << "" << std::right;
  for (const char* n : kErrorNames) os << std::setw(11) << n;
  os << "\n";
  auto row = [&](const char* label, const std::array<double, 5>& v) {
    os << std::left << std::setw(10) << label << std::right;
    for (double x : v) os << std::setw(11) << fmt_num(x);
    os << "\n";
  };
  row("MIAE", ix.miae);
  row("mean", ix.mean);
  row("std", ix.std);
  row("peak", ix.peak);
  os << std::left << std::setw(10) << "" << std::right;
  for (const char* n : kTauNames) os << std::setw(11) << n;
  os << "\n";
  os << std::left << std::setw(10) << "MIAC" << std::right;
  for (double x : ix.miac) os << std::setw(11) << fmt_num(x);
  os << "\n" << std::left << std::setw(10) << "sat. [s]" << std::right;
  for (double x : ix.saturated_s) os << std::setw(11) << fmt_num(x);
  os << "\nRMS ‖e_L‖ = " << fmt_num(ix.rms_e_L) << " m   RMS ‖e_A‖ = " << fmt_num(ix.rms_e_A)
     << " rad   mean K = " << fmt_num(ix.mean_K) << " J\n";
  return os.str();
}

}  // namespace auvdx::studies
