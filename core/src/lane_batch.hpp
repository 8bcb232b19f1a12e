#pragma once
/// \file lane_batch.hpp
/// The lane-parallel pieces of one batch (private to batch.cpp, which runs the batch loop): the
/// closed loop's view of the lane-parallel scalar of auvdx/lanes/lanes.hpp (its lane count and
/// mask, the angle wrap, the saturation and the plant's acceleration lane by lane), packing
/// per-run double structures into lanes, the indices' sums kept lane by lane, the all-lanes
/// divergence filter, the error-series buffer, and the right-hand side compiled for the batch's
/// instruction set.
#include <array>
#include <cstddef>
#include <initializer_list>
#include <limits>
#include <memory>
#include <type_traits>
#include <vector>

#include "auvdx/core/constants.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/core/scalar.hpp"
#include "auvdx/core/simulate.hpp"
#include "auvdx/lanes/lanes.hpp"
#include "input_tape.hpp"

namespace auvdx {

/// A batch carries kLanes closed loops, and its truth values are per lane (scalar.hpp).
template <LaneIsa I>
struct ScalarTraits<LanesT<I>> {
  using Mask = LaneMaskT<I>;
  static constexpr int lanes = kLanes;
};

/// wrap_offset of simulate.hpp per lane, by wrap_angle's operations in its order:
/// (a − 2π⌈(a − π)/2π⌉) − a.
template <LaneIsa I>
LanesT<I> wrap_offset(const LanesT<I>& a) {
  using L = LanesT<I>;
  const L w = a - L(kTwoPi) * ceil((a - L(kPi)) / L(kTwoPi));
  return w - a;
}

/// Actuator saturation per lane (the scalar saturate() of controller.hpp, lane by lane).
template <LaneIsa I>
LanesT<I> saturate(const LanesT<I>& x, double lim, bool apply, LaneMaskT<I>& flag) {
  const LanesT<I> l(lim), ml(-lim);
  flag = (x > l) | (x < ml);
  if (!apply) return x;
  return select(flag, select(x > LanesT<I>(0.0), l, ml), x);
}

/// ν̇ = M⁻¹(F + τ + f) of vehicle.hpp's plant_acceleration, rounded in each lane exactly as
/// the scalar path rounds it. The scalar path's 3×3 product is Eigen's, whose summation order
/// depends on the build: with 2- or 4-double packets and no FMA (the default flags) rows 0 and
/// 1 are one packet, (p0 + p1) + p2, and row 2 its scalar tail, p0 + (p1 + p2), which the lanes
/// repeat; in a build whose scalar path has FMA (e.g. -march=native on an AVX-512 machine) each
/// lane calls the double product itself. test_batch checks the outcome bit for bit.
template <LaneIsa I>
Vec5<LanesT<I>> plant_acceleration(const Model<LanesT<I>>& md, const Vec5<LanesT<I>>& g) {
  using L = LanesT<I>;
  Vec5<L> nu_dot;
#if defined(__FMA__) || defined(__AVX512F__)
  Model<double> lane;
  for (int j = 0; j < kLanes; ++j) {
    for (int k = 0; k < 9; ++k) lane.inv_uwq.data()[k] = md.inv_uwq.data()[k].lane(j);
    for (int k = 0; k < 4; ++k) lane.inv_vr.data()[k] = md.inv_vr.data()[k].lane(j);
    Vec5d gj;
    for (int k = 0; k < 5; ++k) gj[k] = g[k].lane(j);
    const Vec5d a = plant_acceleration(lane, gj);
    for (int k = 0; k < 5; ++k) nu_dot[k].set_lane(j, a[k]);
  }
#else
  const L a[3] = {g[0], g[2], g[3]};
  const auto& m = md.inv_uwq;
  const auto& v = md.inv_vr;
  nu_dot[0] = (m(0, 0) * a[0] + m(0, 1) * a[1]) + m(0, 2) * a[2];
  nu_dot[1] = v(0, 0) * g[1] + v(0, 1) * g[4];
  nu_dot[2] = (m(1, 0) * a[0] + m(1, 1) * a[1]) + m(1, 2) * a[2];
  nu_dot[3] = m(2, 0) * a[0] + (m(2, 1) * a[1] + m(2, 2) * a[2]);
  nu_dot[4] = v(1, 0) * g[1] + v(1, 1) * g[4];
#endif
  return nu_dot;
}

namespace batch_detail {

// ---- packing per-lane double structures into lane-parallel ones ----

template <class T, class F>
void visit_scalars(Model<T>& m, F&& f) {
  for (T* p : {&m.m,    &m.m11,  &m.m22,  &m.m33,    &m.m44,  &m.m55,  &m.m14,  &m.m25,  &m.m34,
               &m.m_zg, &m.x_g,  &m.z_g,  &m.weight, &m.X_u,  &m.Y_v,  &m.Z_w,  &m.M_q,  &m.N_r,
               &m.X_q,  &m.Y_r,  &m.Z_q,  &m.M_u,    &m.M_w,  &m.N_v,  &m.X_uu, &m.Y_vv, &m.Z_ww,
               &m.M_qq, &m.N_rr, &m.X_qq, &m.Y_rr,   &m.Z_qq, &m.M_uu, &m.M_ww, &m.N_vv}) {
    f(*p);
  }
  for (int i = 0; i < 9; ++i) f(m.inv_uwq.data()[i]);
  for (int i = 0; i < 4; ++i) f(m.inv_vr.data()[i]);
}
// Every field above is packed: a field added to Model must be added to the list.
static_assert(sizeof(Model<double>) == (35 + 9 + 4) * sizeof(double),
              "Model<T> changed: update visit_scalars(Model)");

template <class T, class F>
void visit_scalars(NominalModel<T>& n, F&& f) {
  visit_scalars(n.md, f);
  for (T* p :
       {&n.Y14, &n.Y25, &n.Y34, &n.N1, &n.N4, &n.N5, &n.W, &n.t_m, &n.t_m11, &n.t_m22, &n.t_m33,
        &n.t_m14, &n.t_m25, &n.t_m34, &n.t_N1, &n.t_N4, &n.t_N5, &n.t_weight, &n.t_mzg}) {
    f(*p);
  }
}
constexpr std::size_t round_up(std::size_t n, std::size_t a) {
  return (n + a - 1) / a * a;
}
static_assert(sizeof(NominalModel<double>) == round_up(sizeof(Model<double>) + 19 * sizeof(double),
                                                       alignof(NominalModel<double>)),
              "NominalModel<T> changed: update visit_scalars(NominalModel)");

template <class T, class F>
void visit_scalars(Gains<T>& g, F&& f) {
  for (int i = 0; i < static_cast<int>(kGainInfo.size()); ++i) f(gain_ref(g, i));
}
static_assert(sizeof(Gains<double>) == 15 * sizeof(double), "Gains<T> changed");

template <class T, class F>
void visit_scalars(SimState<T>& y, F&& f) {
  for (int i = 0; i < 16; ++i) f(y[i]);
}

/// The lane-parallel X whose lane j is src[j] (X = Model, NominalModel, Gains, SimState).
template <class XL, class XD>
XL pack(const std::array<XD, kLanes>& src) {
  std::array<std::vector<double>, kLanes> fields;
  for (int j = 0; j < kLanes; ++j) {
    XD copy = src[j];
    visit_scalars(copy, [&](double& v) { fields[j].push_back(v); });
  }
  XL out;
  std::size_t k = 0;
  visit_scalars(out, [&](auto& v) {
    alignas(64) std::array<double, kLanes> a;
    for (int j = 0; j < kLanes; ++j) a[j] = fields[j][k];
    v = std::remove_reference_t<decltype(v)>::load(a.data());
    ++k;
  });
  return out;
}

/// Lane j of a lane-parallel state.
inline SimState<double> lane_state(const std::array<std::array<double, kLanes>, 16>& y, int j) {
  SimState<double> s;
  for (int i = 0; i < 16; ++i) s[i] = y[i][j];
  return s;
}

template <class L>
void store_state(const SimState<L>& y, std::array<std::array<double, kLanes>, 16>& out) {
  for (int i = 0; i < 16; ++i) y[i].store(out[i].data());
}

/// MetricsSums lane by lane: the same sums, in the same order, as MetricsAccumulator::add.
/// A lane adds only while `active` (its run has not ended).
template <class L>
struct LaneSums {
  std::array<L, 5> sum_abs, sum, sum_sq, peak, max, min;
  std::array<L, 3> sum_abs_tau, sat_count;
  std::array<mask_t<L>, 3> last_sat;
  L sum_eL2, sum_eA2, sum_K;

  LaneSums() {
    for (auto* a : {&sum_abs, &sum, &sum_sq, &peak}) a->fill(L(0.0));
    max.fill(L(MetricsSums::kNoMax));
    min.fill(L(MetricsSums::kNoMin));
    sum_abs_tau.fill(L(0.0));
    sat_count.fill(L(0.0));
    last_sat.fill(mask_t<L>(false));
    sum_eL2 = sum_eA2 = sum_K = L(0.0);
  }

  /// Sample k of the runs (k = 0 the first).
  void add(const Sample<L>& s, const mask_t<L>& active, long k) {
    auto acc = [&](L& total, const L& x) { total = select(active, total + x, total); };
    for (int i = 0; i < 5; ++i) {
      const L& e = s.error[i];
      const L a = abs(e);
      acc(sum_abs[i], a);
      acc(sum[i], e);
      acc(sum_sq[i], e * e);
      peak[i] = select(active & (peak[i] < a), a, peak[i]);  // std::max(peak, a)
      max[i] = select(active & (max[i] < e), e, max[i]);     // std::max(max, e)
      min[i] = select(active & (e < min[i]), e, min[i]);     // std::min(min, e)
    }
    // The saturated interval [t_{k−1}, t_k) counts when sample k − 1 was saturated.
    for (int i = 0; i < 3; ++i) {
      acc(sum_abs_tau[i], abs(s.tau[i]));
      if (k > 0) sat_count[i] = select(active & last_sat[i], sat_count[i] + L(1.0), sat_count[i]);
      last_sat[i] = s.saturated[i];
    }
    acc(sum_eL2, s.error[0] * s.error[0] + s.error[1] * s.error[1] + s.error[2] * s.error[2]);
    acc(sum_eA2, s.error[3] * s.error[3] + s.error[4] * s.error[4]);
    acc(sum_K, s.kinetic_energy);
  }

  /// The sums of lane j after `n` samples.
  MetricsSums lane(int j, long n) const {
    MetricsSums m;
    m.n = n;
    for (int i = 0; i < 5; ++i) {
      m.sum_abs[i] = sum_abs[i].lane(j);
      m.sum[i] = sum[i].lane(j);
      m.sum_sq[i] = sum_sq[i].lane(j);
      m.peak[i] = peak[i].lane(j);
      m.max[i] = max[i].lane(j);
      m.min[i] = min[i].lane(j);
    }
    for (int i = 0; i < 3; ++i) {
      m.sum_abs_tau[i] = sum_abs_tau[i].lane(j);
      m.sat_count[i] = static_cast<long>(sat_count[i].lane(j));
    }
    m.sum_eL2 = sum_eL2.lane(j);
    m.sum_eA2 = sum_eA2.lane(j);
    m.sum_K = sum_K.lane(j);
    return m;
  }
};

/// Lanes that may have diverged at a sample: the tests of check_divergence,
/// controller_state_absurd and all_finite (simulate.hpp) on every lane at once, with the same
/// operations in the same order, so a lane left out here passes them all; a lane kept is then
/// checked by those functions themselves (which name the reason).
template <class L>
mask_t<L> may_have_diverged(const DivergenceBounds& b, const std::array<double, 3>& limit,
                            const SimState<L>& y, const SimState<L>& k1, const Sample<L>& s) {
  const L big(std::numeric_limits<double>::max());  // |x| ≤ max: finite (NaN fails too)
  mask_t<L> ok = abs(y[0]) <= big;
  for (int i = 1; i < 16; ++i) ok = ok & (abs(y[i]) <= big);
  for (int i = 0; i < 16; ++i) ok = ok & (abs(k1[i]) <= big);
  const L ex = y[0] - L(s.p_d[0]), ey = y[1] - L(s.p_d[1]), ez = y[2] - L(s.p_d[2]);
  ok = ok & (sqrt(ex * ex + ey * ey + ez * ez) <= L(b.max_position_error_m));
  ok = ok & (abs(y[3]) <= L(b.max_pitch_rad));
  ok = ok & (sqrt(y[5] * y[5] + y[6] * y[6] + y[7] * y[7]) <= L(b.max_speed_m_s));
  ok = ok & (abs(y[8]) <= L(b.max_rate_rad_s)) & (abs(y[9]) <= L(b.max_rate_rad_s));
  for (int i = 0; i < 3; ++i) {
    const L bound(b.max_command_ratio * limit[i]);
    ok = ok & (abs(s.f_hat[i]) <= bound) & (abs(s.tau_cmd[i]) <= bound);
  }
  return !ok;
}

/// Each lane's five error series of one batch (for the settling times), lane j's series i at
/// data() + (5j + i)·capacity; kept from batch to batch of one run_batch call, so their pages
/// are touched once.
class SeriesBuffer {
 public:
  explicit SeriesBuffer(std::size_t capacity)
      : capacity_(capacity), data_(new double[kLanes * 5 * capacity]) {}
  std::size_t capacity() const { return capacity_; }
  double* series(int lane, int i) { return data_.get() + (5 * lane + i) * capacity_; }

 private:
  std::size_t capacity_;
  std::unique_ptr<double[]> data_;
};

/// The right-hand side of a batch, compiled for the batch's instruction set: the one
/// out-of-line copy of detail::Rhs (everything inlined into it) that the integrator's three
/// stages call.
template <class L>
struct IsaRhs;
#define AUVDX_ISA_RHS(ISA, TARGET)                                                         \
  template <>                                                                              \
  struct IsaRhs<LanesT<ISA>> {                                                             \
    using L = LanesT<ISA>;                                                                 \
    detail::Rhs<L, L, InputCursor> f;                                                      \
    TARGET [[gnu::noinline]] AUVDX_FLATTEN void operator()(double t, const SimState<L>& y, \
                                                           SimState<L>& dy) {              \
      f(t, y, dy);                                                                         \
    }                                                                                      \
  };
AUVDX_ISA_RHS(LaneIsa::kSse2, )
AUVDX_ISA_RHS(LaneIsa::kAvx2, AUVDX_TARGET_AVX2)
AUVDX_ISA_RHS(LaneIsa::kAvx512, AUVDX_TARGET_AVX512)
#undef AUVDX_ISA_RHS

}  // namespace batch_detail
}  // namespace auvdx
