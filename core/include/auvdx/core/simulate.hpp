#pragma once
/// \file simulate.hpp
/// One closed-loop (or open-loop) run, in any scalar T. The state is
/// y = [η (5), ν (5), ∫ζ_e (3), f̂ (3)]; the plant uses the true, coupled M; the controller is
/// continuous-time and is evaluated at every integrator stage. At each sample time
/// t_k = kΔt (k = 0..N) the observer receives a Sample built from the first stage.
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <string>

#include "auvdx/core/constants.hpp"
#include "auvdx/core/controller.hpp"
#include "auvdx/core/errors.hpp"
#include "auvdx/core/exogenous.hpp"
#include "auvdx/core/integrator.hpp"
#include "auvdx/core/run.hpp"

/// The right-hand side is flattened (every call inside it inlined): the Jet and lane
/// instantiations then run without one out-of-line call per operation. Sanitizer builds define
/// AUVDX_NO_FLATTEN, since instrumenting the flattened Jet instantiations takes tens of minutes
/// per translation unit; the arithmetic is the same either way.
#if defined(AUVDX_NO_FLATTEN)
#define AUVDX_FLATTEN
#else
#define AUVDX_FLATTEN [[gnu::flatten]]
#endif

namespace auvdx {

template <class T>
using SimState = Eigen::Matrix<T, 16, 1>;

/// Everything recorded at one sample instant.
template <class T>
struct Sample {
  double t;
  Vec5<T> eta, nu;
  Vec5<T> zeta;            ///< controller's quasi-velocities ζ = Ŷ⁻¹ν (ν for CL)
  std::array<T, 5> error;  ///< x_e, y_e, z_e (body, (15)–(17)), θ_e, ψ_e (wrapped)
  std::array<T, 3> mu, tau_cmd, tau, S, f_hat, int_e;
  std::array<mask_t<T>, 3> saturated;  ///< per lane for a lane-parallel T (scalar.hpp)
  T kinetic_energy;                    ///< ½ νᵀMν with the true M
  Eigen::Vector3d p_d;                 ///< desired position
  double theta_d, psi_d;
};

struct SimStatus {
  bool diverged = false;
  double diverged_at_s = 0.0;
  std::string reason;  ///< why it diverged
  long steps = 0;      ///< steps completed
  double end_time_s = 0.0;
};

/// The assembled closed loop in scalar T: true plant, controller model, gains, and the run
/// it was built from (held by value: the Run shares its parts, so this is cheap and safe).
/// The plant and the controller's model are in the parameter scalar P: T itself, or double in
/// a Jet run whose parameters do not enter the models (only gains differentiated, the CG
/// fixed), which makes every coefficient × state product a double × Jet product.
template <class T, class P = T>
struct ClosedLoop {
  RunSpec run;
  Model<P> plant;
  NominalModel<P> nominal;
  Gains<T> gains;
  ActuatorSettings actuators;  ///< derived from the vehicle and the controller
};

/// The actuator settings the law uses, from the vehicle (limits, enforced) and the
/// controller (anti-windup).
/// Reading R19 (core/MODEL.md): the limits are the vehicle's.
inline ActuatorSettings actuator_settings(const RunSpec& r) {
  return ActuatorSettings(r.vehicle().actuator_limits(), r.vehicle().limits_enforced(),
                          r.controller().anti_windup);
}

/// The closed loop with gains and CG given in scalar T (the tuner differentiates through
/// them); everything else comes from `r`.
template <class T>
ClosedLoop<T> make_closed_loop(const RunSpec& r, const Gains<T>& gains, const T& x_g,
                               const T& z_g) {
  const VehicleParams& p = r.vehicle().params();
  // Reading R1 (core/MODEL.md): the plant is the true, coupled vehicle for every controller.
  return ClosedLoop<T>{r, make_model<T>(p, x_g, z_g),
                       make_nominal<T>(p, x_g, z_g, r.controller().kind, r.controller().nominal),
                       gains, actuator_settings(r)};
}

/// The closed loop with gains in scalar T and both models in double (the CG and every
/// coefficient as in `r`): the Jet run of a derivative in the gains only.
template <class T>
ClosedLoop<T, double> make_closed_loop(const RunSpec& r, const Gains<T>& gains) {
  const VehicleParams& p = r.vehicle().params();
  const double x_g = r.vehicle().x_g_m(), z_g = r.vehicle().z_g_m();
  return ClosedLoop<T, double>{
      r, make_model<double>(p, x_g, z_g),
      make_nominal<double>(p, x_g, z_g, r.controller().kind, r.controller().nominal), gains,
      actuator_settings(r)};
}

template <class T>
ClosedLoop<T> make_closed_loop(const RunSpec& r) {
  return make_closed_loop<T>(r, r.controller().gains.gains.template cast<T>(),
                             T(r.vehicle().x_g_m()), T(r.vehicle().z_g_m()));
}

/// wrap_angle(a) − a for the value of a, as a T: the multiple of 2π that wraps it into
/// (−π, π] (bookkeeping on the value: a Jet's derivatives are those of a; a lane-parallel T
/// has its own, core/src/lane_batch.hpp).
template <class T>
T wrap_offset(const T& a) {
  return map_value(a, [](double x) { return wrap_angle(x) - x; });
}

namespace detail {

/// The closed loop's right-hand side. `Exo` supplies the time-only inputs: Exogenous, or a
/// batch's view of inputs shared by its batches (core/src/input_tape.hpp), with the same
/// stage_of, set_base, inputs and attitude.
template <class T, class P = T, class Exo = Exogenous>
struct Rhs {
  const ClosedLoop<T, P>& cl;
  Exo& exo;
  Sample<T>* sample = nullptr;  ///< filled when non-null
  /// Batched runs only: each lane's disturbance scale (`exo` then evaluates f unscaled).
  const T* disturbance_scale = nullptr;

  // Flattened: the law, the plant and every scalar operation inline into one body, which
  // for a lane-parallel or Jet T keeps the operands in registers instead of passing them
  // through memory call by call (inlining changes no rounding: no FMA, no reassociation).
  AUVDX_FLATTEN void operator()(double t, const SimState<T>& y, SimState<T>& dy) {
    using std::cos;
    using std::sin;
    const Vec5<T> eta = y.template segment<5>(0);
    const Vec5<T> nu = y.template segment<5>(5);
    T st, ct, sp, cp;
    if constexpr (lanes_of < T >> 1) {
      sincos(eta[3], st, ct);
      sincos(eta[4], sp, cp);
    } else {
      st = sin(eta[3]);
      ct = cos(eta[3]);
      sp = sin(eta[4]);
      cp = cos(eta[4]);
    }
    const Vec5<T> eta_dot = kinematics(nu, st, ct, sp, cp);
    int stage = exo.stage_of(t);
    if (stage < 0) {
      exo.set_base(t);
      stage = 0;
    }
    const TimeInputs& in = exo.inputs(stage);
    const ReferencePoint& ref = in.ref;
    const Vec5d& f = in.f;

    // Built in place (no default-constructed output assigned over: for a Jet T that is a
    // zeroing and a copy of every derivative part).
    const ControlOutput<T> co =
        cl.run.controller().kind == ControllerKind::kOpenLoop
            ? open_loop_output(t, eta, st, ct, sp, cp, ref)
            : control(cl.nominal, cl.gains, cl.actuators,
                      ControlInput<T>{&eta, &nu, &eta_dot, st, ct, sp, cp, &ref, &in.motion,
                                      y.data() + 10, y.data() + 13});
    const std::array<T, 3>& tau = co.tau;
    for (int i = 0; i < 3; ++i) {
      dy[10 + i] = co.d_int[i];
      dy[13 + i] = co.d_fhat[i];
    }
    // Reading R5 (core/MODEL.md): the disturbance f(t) is added to the right-hand side of (5).
    Vec5<T> gen = generalised_forces(cl.plant, nu, st, ct);
    auto add_inputs = [&](const auto& fd) {
      gen[0] += tau[0] + fd[0];
      gen[1] += fd[1];
      gen[2] += fd[2];
      gen[3] += tau[1] + fd[3];
      gen[4] += tau[2] + fd[4];
    };
    if constexpr (lanes_of < T >> 1) {
      std::array<T, 5> fT;
      for (int i = 0; i < 5; ++i) fT[i] = *disturbance_scale * T(f[i]);
      add_inputs(fT);
    } else {
      add_inputs(f);  // f in double: a Jet's sum with it has the same value and derivative
    }
    dy.template segment<5>(0) = eta_dot;
    dy.template segment<5>(5) = plant_acceleration(cl.plant, gen);

    if (sample != nullptr) fill_sample(t, y, eta, nu, in, co);
  }

  /// The open loop's "law": the scenario's input τ(t), saturated; no controller state (its
  /// derivatives are zero).
  ControlOutput<T> open_loop_output(double t, const Vec5<T>& eta, const T& st, const T& ct,
                                    const T& sp, const T& cp, const ReferencePoint& ref) const {
    ControlOutput<T> co;
    const auto ol = cl.run.scenario().open_loop.eval(t);
    for (int i = 0; i < 3; ++i) {
      co.tau_cmd[i] = T(ol[i]);
      co.tau[i] =
          saturate(co.tau_cmd[i], cl.actuators.limit[i], cl.actuators.limits_on, co.saturated[i]);
      co.d_int[i] = co.d_fhat[i] = co.mu[i] = co.mu_dot[i] = co.S[i] = co.zeta_e[i] = T(0.0);
    }
    // The errors (15)–(17) are still defined against the scenario's trajectory.
    co.body_error = body_frame_errors(st, ct, sp, cp, T(eta[0] - T(ref.p[0])),
                                      T(eta[1] - T(ref.p[1])), T(eta[2] - T(ref.p[2])));
    return co;
  }

  void fill_sample(double t, const SimState<T>& y, const Vec5<T>& eta, const Vec5<T>& nu,
                   const TimeInputs& in, const ControlOutput<T>& co) {
    Sample<T>& sm = *sample;
    const ReferencePoint& ref = in.ref;
    const AttitudeReference att = exo.attitude(in);
    sm.t = t;
    sm.eta = eta;
    sm.nu = nu;
    sm.zeta = nu;
    sm.zeta[0] = nu[0] - cl.nominal.Y14 * nu[3];
    sm.zeta[1] = nu[1] - cl.nominal.Y25 * nu[4];
    sm.zeta[2] = nu[2] - cl.nominal.Y34 * nu[3];
    for (int i = 0; i < 3; ++i) sm.error[i] = co.body_error[i];
    // Reading R8 (core/MODEL.md): the reported ψ_e is wrapped to (−π, π]; θ_e is not.
    sm.error[3] = eta[3] - T(att.theta_d);
    const T raw = eta[4] - T(att.psi_d);
    sm.error[4] = raw + wrap_offset(raw);
    sm.mu = co.mu;
    sm.tau_cmd = co.tau_cmd;
    sm.tau = co.tau;
    sm.S = co.S;
    sm.saturated = co.saturated;
    for (int i = 0; i < 3; ++i) {
      sm.int_e[i] = y[10 + i];
      sm.f_hat[i] = y[13 + i];
    }
    sm.kinetic_energy = kinetic_energy(cl.plant, nu);
    sm.p_d = ref.p;
    sm.theta_d = att.theta_d;
    sm.psi_d = att.psi_d;
  }
};

template <class T>
bool all_finite(const SimState<T>& y) {
  for (int i = 0; i < 16; ++i) {
    if (!is_finite_value(y[i])) return false;
  }
  return true;
}

/// The reason for an absurd controller state on channel i (cold path: built only once).
[[gnu::cold]] inline std::string absurd_reason(int i, bool on_f, double value, double ratio,
                                               double limit) {
  static const char* const kChannel[3] = {"u", "q", "r"};
  static const char* const kUnit[3] = {"N", "N m", "N m"};
  return std::string(on_f ? "disturbance estimate |f_hat_" : "command |tau_cmd_") + kChannel[i] +
         "| = " + fmt_value(value) + " " + kUnit[i] + " beyond " + fmt_value(ratio) +
         " x the tau_" + kChannel[i] + " limit " + fmt_value(limit) + " " + kUnit[i];
}

/// Reading R26 (core/MODEL.md): a closed-loop run also diverges on its controller state.
/// The law's command or its disturbance estimate beyond `ratio` times the actuator limit of
/// its channel (closed loop only: an open-loop command is the user's input, not a state).
template <class T>
bool controller_state_absurd(double ratio, const std::array<double, 3>& limit, const Sample<T>& sm,
                             std::string& reason) {
  for (int i = 0; i < 3; ++i) {
    const double bound = ratio * limit[i];
    const double f = std::abs(value_of(sm.f_hat[i])), tc = std::abs(value_of(sm.tau_cmd[i]));
    // One comparison each: NaN and ±inf fail `<= bound` too.
    if (f <= bound && tc <= bound) [[likely]]
      continue;
    const bool on_f = !(f <= bound);
    reason = absurd_reason(i, on_f, on_f ? f : tc, ratio, limit[i]);
    return true;
  }
  return false;
}

/// Checks the state at a sample instant against the bounds; `p_d` is the desired position
/// there (from the sample, so the trajectory is not evaluated twice).
template <class T>
bool check_divergence(const DivergenceBounds& b, const SimState<T>& y, const Eigen::Vector3d& p_d,
                      std::string& reason) {
  for (int i = 0; i < 16; ++i) {
    if (!is_finite_value(y[i])) {
      reason = "non-finite state";
      return true;
    }
  }
  const double ex = value_of(y[0]) - p_d[0], ey = value_of(y[1]) - p_d[1],
               ez = value_of(y[2]) - p_d[2];
  const double pos_err = std::sqrt(ex * ex + ey * ey + ez * ez);
  if (pos_err > b.max_position_error_m) {
    reason = "position error " + std::to_string(pos_err) + " m beyond " +
             std::to_string(b.max_position_error_m) + " m";
    return true;
  }
  if (std::abs(value_of(y[3])) > b.max_pitch_rad) {
    reason = "pitch beyond " + std::to_string(b.max_pitch_rad) + " rad";
    return true;
  }
  const double speed = std::sqrt(value_of(y[5]) * value_of(y[5]) + value_of(y[6]) * value_of(y[6]) +
                                 value_of(y[7]) * value_of(y[7]));
  if (speed > b.max_speed_m_s) {
    reason = "speed beyond " + std::to_string(b.max_speed_m_s) + " m/s";
    return true;
  }
  if (std::abs(value_of(y[8])) > b.max_rate_rad_s || std::abs(value_of(y[9])) > b.max_rate_rad_s) {
    reason = "angular rate beyond " + std::to_string(b.max_rate_rad_s) + " rad/s";
    return true;
  }
  return false;
}

}  // namespace detail

/// Initial state: vehicle at the scenario's pose and velocity, controller states zero.
/// Reading R9 (core/MODEL.md): §4.1's initial points are η(0); the bundled scenarios start
/// at rest.
template <class T>
SimState<T> initial_state(const Scenario& s) {
  SimState<T> y;
  for (int i = 0; i < 16; ++i) y[i] = T(0.0);
  for (int i = 0; i < 5; ++i) {
    y[i] = T(s.initial_pose[i]);
    y[5 + i] = T(s.initial_velocity[i]);
  }
  return y;
}

/// Runs the loop; `observer(const Sample<T>&)` is called at t_0..t_N (or up to divergence).
/// Reading R22 (core/MODEL.md): fixed-step Bogacki–Shampine, the controller evaluated at every
/// stage. Reading R26 (core/MODEL.md): divergence is checked at every sample and ends the run.
template <class T, class P, class Observer>
SimStatus simulate(const ClosedLoop<T, P>& cl, Observer&& observer) {
  const Scenario& s = cl.run.scenario();
  const double h = s.time_step_s;
  const long n = s.sample_count() - 1;
  Exogenous exo(s, h);
  detail::Rhs<T, P> rhs{cl, exo};
  Sample<T> sample;
  SimState<T> y = initial_state<T>(s);
  SimState<T> k1;
  SimStatus st;
  const bool closed_loop = cl.run.controller().kind != ControllerKind::kOpenLoop;
  rhs.sample = &sample;
  rhs(0.0, y, k1);
  observer(static_cast<const Sample<T>&>(sample));
  for (long i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * h;
    const double t_next = static_cast<double>(i + 1) * h;
    rhs.sample = nullptr;
    y = bs3_step(rhs, t, y, k1, h);
    rhs.sample = &sample;
    exo.set_base(t_next);
    rhs(t_next, y, k1);  // first stage of the next step; fills the sample at t_next
    if (detail::check_divergence(s.divergence, y, sample.p_d, st.reason) ||
        (closed_loop && detail::controller_state_absurd(s.divergence.max_command_ratio,
                                                        cl.actuators.limit, sample, st.reason)) ||
        !detail::all_finite(k1)) {
      if (st.reason.empty()) st.reason = "non-finite state derivative";
      st.diverged = true;
      st.diverged_at_s = t_next;
      st.steps = i;
      st.end_time_s = t;
      return st;
    }
    observer(static_cast<const Sample<T>&>(sample));
  }
  st.steps = n;
  st.end_time_s = static_cast<double>(n) * h;
  return st;
}

}  // namespace auvdx
