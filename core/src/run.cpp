// The run description: scenario validation, open-loop input, RunSpec assembly.
#include "auvdx/core/run.hpp"

#include <cmath>

#include "auvdx/core/constants.hpp"
#include "auvdx/core/errors.hpp"

namespace auvdx {

std::array<double, 3> OpenLoopInput::eval(double t) const {
  if (table.empty()) return {0, 0, 0};
  if (t <= table.front().t_s)
    return {table.front().tau_u_N, table.front().tau_q_N_m, table.front().tau_r_N_m};
  for (std::size_t i = 1; i < table.size(); ++i) {
    if (t < table[i].t_s) {
      const Row& a = table[i - 1];
      const Row& b = table[i];
      const double s = (t - a.t_s) / (b.t_s - a.t_s);
      return {a.tau_u_N + s * (b.tau_u_N - a.tau_u_N),
              a.tau_q_N_m + s * (b.tau_q_N_m - a.tau_q_N_m),
              a.tau_r_N_m + s * (b.tau_r_N_m - a.tau_r_N_m)};
    }
  }
  return {table.back().tau_u_N, table.back().tau_q_N_m, table.back().tau_r_N_m};
}

long Scenario::sample_count() const {
  return std::llround(duration_s / time_step_s) + 1;
}

namespace {

void check_signal(const std::string& source, const std::string& key, const Signal& s) {
  if (s.polynomial.size() > static_cast<std::size_t>(Signal::kMaxPolynomialTerms)) {
    throw InputError(source, key + ".polynomial",
                     "expected a list of 1 to " + std::to_string(Signal::kMaxPolynomialTerms) +
                         " numbers, got " + std::to_string(s.polynomial.size()));
  }
  for (double c : s.polynomial) check_range(source, key + ".polynomial", c, -1e7, 1e7);
  for (const Sinusoid& sn : s.sinusoids) {
    check_range(source, key + ".sinusoids.amplitude", sn.amplitude, -1e7, 1e7);
    check_range(source, key + ".sinusoids.omega_rad_s", sn.omega_rad_s, 0.0, 1e4);
    check_range(source, key + ".sinusoids.phase_rad", sn.phase_rad, -1e3, 1e3);
  }
}

}  // namespace

void Scenario::validate(const std::string& source) const {
  using L = ScenarioLimits;
  check_positive(source, "duration_s", duration_s, L::kMaxDuration_s);
  check_positive(source, "time_step_s", time_step_s, L::kMaxTimeStep_s);
  if (time_step_s > duration_s) {
    throw InputError(source, "time_step_s", "must not exceed duration_s");
  }
  static const char* pose[5] = {"x_m", "y_m", "z_m", "theta_rad", "psi_rad"};
  const double pose_hi[5] = {L::kMaxPosition_m, L::kMaxPosition_m, L::kMaxPosition_m,
                             L::kMaxPitch_rad, kPi};
  static const char* vel[5] = {"u_m_s", "v_m_s", "w_m_s", "q_rad_s", "r_rad_s"};
  const double vel_hi[5] = {L::kMaxSpeed_m_s, L::kMaxSpeed_m_s, L::kMaxSpeed_m_s, L::kMaxRate_rad_s,
                            L::kMaxRate_rad_s};
  for (int i = 0; i < 5; ++i) {
    check_range(source, std::string("initial_pose.") + pose[i], initial_pose[i], -pose_hi[i],
                pose_hi[i]);
    check_range(source, std::string("initial_velocity.") + vel[i], initial_velocity[i], -vel_hi[i],
                vel_hi[i]);
  }
  check_positive(source, "divergence.max_position_error_m", divergence.max_position_error_m, 1e7);
  check_positive(source, "divergence.max_speed_m_s", divergence.max_speed_m_s, 1e4);
  check_positive(source, "divergence.max_rate_rad_s", divergence.max_rate_rad_s, 1e3);
  check_positive(source, "divergence.max_pitch_rad", divergence.max_pitch_rad, 1.5);
  check_range(source, "divergence.max_command_ratio", divergence.max_command_ratio,
              L::kMinCommandRatio, L::kMaxCommandRatio);
  static const char* axes[3] = {"trajectory.x", "trajectory.y", "trajectory.z"};
  for (int i = 0; i < 3; ++i) check_signal(source, axes[i], trajectory.axis[i]);
  static const char* ch[5] = {"disturbance.u", "disturbance.v", "disturbance.w", "disturbance.q",
                              "disturbance.r"};
  for (int i = 0; i < 5; ++i) check_signal(source, ch[i], disturbance.channel[i]);
  check_range(source, "disturbance.scale", disturbance.scale, -1e3, 1e3);
  if (open_loop.table.empty())
    throw InputError(source, "open_loop.table", "needs at least one row");
  for (std::size_t i = 0; i < open_loop.table.size(); ++i) {
    const OpenLoopInput::Row& r = open_loop.table[i];
    check_range(source, "open_loop.table.t_s", r.t_s, 0, 1e7);
    check_range(source, "open_loop.table.tau_u_N", r.tau_u_N, -1e8, 1e8);
    check_range(source, "open_loop.table.tau_q_N_m", r.tau_q_N_m, -1e8, 1e8);
    check_range(source, "open_loop.table.tau_r_N_m", r.tau_r_N_m, -1e8, 1e8);
    if (i > 0 && r.t_s <= open_loop.table[i - 1].t_s) {
      throw InputError(source, "open_loop.table", "rows must have strictly increasing t_s");
    }
  }
  // Reading R6 (core/MODEL.md): (14) needs a non-zero horizontal speed at every instant of the
  // run: checked every 0.5 s
  // (and at the end) over [0, duration_s].
  const long checks = static_cast<long>(std::ceil(duration_s / 0.5));
  for (long k = 0; k <= checks; ++k) {
    const double t = std::min(static_cast<double>(k) * 0.5, duration_s);
    const ReferencePoint p = trajectory.eval(t);
    if (std::hypot(p.dp[0], p.dp[1]) < 1e-6) {
      throw InputError(source, "trajectory",
                       "the trajectory's horizontal speed vanishes at t = " + std::to_string(t) +
                           " s; (14) needs √(ẋ_d² + ẏ_d²) > 0 at every instant");
    }
  }
}

RunSpec::RunSpec(Vehicle vehicle, ControllerConfig controller, Scenario scenario,
                 const std::string& source) {
  if (controller.kind != ControllerKind::kOpenLoop) controller.validate(source);
  scenario.validate(scenario.file.empty() ? source : scenario.file);
  vehicle_ = std::make_shared<const Vehicle>(std::move(vehicle));
  controller_ = std::make_shared<const ControllerConfig>(std::move(controller));
  scenario_ = std::make_shared<const Scenario>(std::move(scenario));
}

RunSpec RunSpec::with_vehicle(Vehicle v) const {
  RunSpec r = *this;
  r.vehicle_ = std::make_shared<const Vehicle>(std::move(v));
  return r;
}

RunSpec RunSpec::with_controller(ControllerConfig c, const std::string& source) const {
  if (c.kind != ControllerKind::kOpenLoop) c.validate(source);
  RunSpec r = *this;
  r.controller_ = std::make_shared<const ControllerConfig>(std::move(c));
  return r;
}

RunSpec RunSpec::with_scenario(Scenario s, const std::string& source) const {
  s.validate(s.file.empty() ? source : s.file);
  RunSpec r = *this;
  r.scenario_ = std::make_shared<const Scenario>(std::move(s));
  return r;
}

}  // namespace auvdx
