// Exact local sensitivities: one closed-loop run in ceres::Jet seeded in the chosen gains and
// CG coordinates, with the smooth indices accumulated in Jet (local.hpp).
#include "auvdx/tuning/local.hpp"

#include <algorithm>
#include <cmath>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/simulate.hpp"
#include "auvdx/core/text.hpp"
#include "ceres_jet.hpp"
#include "evaluate.hpp"

namespace auvdx::tuning {

namespace {

/// The smooth indices of §4.1 in scalar T, summed sample by sample exactly as
/// MetricsAccumulator sums them (same order of operations, so the values agree).
template <class T>
class JetIndices {
 public:
  void operator()(const Sample<T>& s) {
    using std::abs;
    ++n_;
    for (int i = 0; i < 5; ++i) {
      sum_abs_[i] += abs(s.error[i]);
      sum_[i] += s.error[i];
      sum_sq_[i] += s.error[i] * s.error[i];
    }
    for (int i = 0; i < 3; ++i) {
      sum_abs_tau_[i] += abs(s.tau[i]);
      saturated_ = saturated_ || s.saturated[i];
    }
    sum_eL2_ += s.error[0] * s.error[0] + s.error[1] * s.error[1] + s.error[2] * s.error[2];
    sum_eA2_ += s.error[3] * s.error[3] + s.error[4] * s.error[4];
    sum_K_ += s.kinetic_energy;
  }

  /// The smooth indices in smooth_indices() order.
  std::vector<T> finish() const {
    const std::vector<IndexId>& ids = smooth_indices();
    if (n_ == 0) return std::vector<T>(ids.size(), T(0.0));
    std::vector<T> out;
    out.reserve(ids.size());
    for (IndexId id : ids) out.push_back(value(id, T(static_cast<double>(n_))));
    return out;
  }
  bool saturated() const { return saturated_; }

 private:
  /// One smooth index over n samples, formed as finish_indices forms it (core/metrics.cpp).
  T value(IndexId id, const T& n) const {
    const std::size_t k = index_position(id);
    if (id <= IndexId::kMiaePsi) return sum_abs_[k - index_position(IndexId::kMiaeX)] / n;
    if (id <= IndexId::kMeanPsi) return sum_[k - index_position(IndexId::kMeanX)] / n;
    if (id <= IndexId::kStdPsi) {
      const std::size_t i = k - index_position(IndexId::kStdX);
      const T mean = sum_[i] / n;
      return safe_sqrt(sum_sq_[i] / n - mean * mean);
    }
    if (id <= IndexId::kMiacR) return sum_abs_tau_[k - index_position(IndexId::kMiacU)] / n;
    if (id == IndexId::kRmsEL) return safe_sqrt(sum_eL2_ / n);
    if (id == IndexId::kRmsEA) return safe_sqrt(sum_eA2_ / n);
    AUVDX_ASSERT(id == IndexId::kMeanK, "a smooth index");
    return sum_K_ / n;
  }

  /// √x with x ≤ 0 mapped to 0 and a zero derivative there (core clamps the variance at 0 the
  /// same way; √ has no finite derivative at 0).
  static T safe_sqrt(const T& x) {
    using std::sqrt;
    if (!(value_of(x) > 0.0)) return T(0.0);
    return sqrt(x);
  }
  long n_ = 0;
  std::array<T, 5> sum_abs_{}, sum_{}, sum_sq_{};
  std::array<T, 3> sum_abs_tau_{};
  T sum_eL2_{}, sum_eA2_{}, sum_K_{};
  bool saturated_ = false;
};

template <int N>
void run_jet(const RunSpec& run, const Binding& b, LocalSensitivity& out) {
  using J = ceres::Jet<double, N>;
  const std::size_t n = b.size();
  std::vector<J> x(n);
  for (std::size_t j = 0; j < n; ++j) x[j] = J(out.point[j], static_cast<int>(j));
  MetricsAccumulator acc(run.scenario().time_step_s, run.scenario().sample_count());
  JetIndices<J> jacc;
  // The models in double unless the CG is among the parameters (detail::with_closed_loop).
  out.status = detail::with_closed_loop<J>(run, b, std::span<const J>(x), [&](const auto& cl) {
    return simulate(cl, [&](const Sample<J>& s) {
      acc(s);
      jacc(s);
    });
  });
  out.all = acc.finish();
  // Monitored-only limits (not enforced) leave the plant's τ unclamped: smooth throughout.
  out.saturated = jacc.saturated() && run.vehicle().limits_enforced();
  const std::vector<J> ix = jacc.finish();
  out.value.resize(ix.size());
  out.gradient.assign(ix.size() * n, 0.0);
  for (std::size_t i = 0; i < ix.size(); ++i) {
    out.value[i] = ix[i].a;
    for (std::size_t j = 0; j < n; ++j) out.gradient[i * n + j] = ix[i].v[static_cast<int>(j)];
  }
}

}  // namespace

const std::vector<std::string>& smooth_index_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (IndexId id : smooth_indices()) v.emplace_back(index_info(id).name);
    return v;
  }();
  return names;
}

bool is_smooth_index(const std::string& name) {
  for (const IndexInfo& i : kIndexInfo) {
    if (name == i.name) return i.smooth;
  }
  return false;
}

std::string non_smooth_reason(const std::string& name) {
  if (is_smooth_index(name)) return "";
  if (name.rfind("peak_", 0) == 0)
    return "a maximum over the samples (it has kinks where the largest sample changes)";
  if (name.rfind("saturated_s_", 0) == 0)
    return "a count of saturated intervals (piecewise constant in the parameters)";
  if (name.rfind("settling_", 0) == 0)
    return "the time a band is last left (piecewise constant in the parameters)";
  return "not an index";
}

void check_differentiable(const Binding& b, const std::string& source) {
  if (b.size() == 0)
    throw InputError(source, "params", "no parameter given; allowed: the 15 gains, x_g, z_g");
  if (b.size() > kMaxLocalParameters)
    throw InputError(source, "params",
                     std::to_string(b.size()) + " parameters; allowed: at most " +
                         std::to_string(kMaxLocalParameters) + " (the 15 gains, x_g, z_g)");
  for (const Parameter& p : b.parameters()) {
    if (!p.differentiable()) {
      std::vector<std::string> allowed;
      for (const GainInfo& g : kGainInfo) allowed.emplace_back(g.name);
      allowed.insert(allowed.end(), {"x_g", "z_g"});
      throw InputError(source, p.name,
                       "'" + p.name +
                           "' is not differentiable through the Jet path (only the gains and "
                           "the CG are); allowed: " +
                           join(allowed));
    }
  }
}

std::optional<double> LocalSensitivity::elasticity(std::size_t index, std::size_t param) const {
  const double p = point[param], v = value[index];
  if (p == 0.0 || v == 0.0) return std::nullopt;
  return p / v * derivative(index, param);
}

std::size_t LocalSensitivity::index_position(const std::string& name) const {
  const auto it = std::find(indices.begin(), indices.end(), name);
  if (it == indices.end()) {
    const std::string why = non_smooth_reason(name);
    throw InputError("code", name,
                     "'" + name + "' has no exact derivative" +
                         (why == "not an index" ? " (not an index)" : ": it is " + why) +
                         "; allowed: " + join(smooth_index_names()));
  }
  return static_cast<std::size_t>(it - indices.begin());
}

LocalSensitivity local_sensitivity(const RunSpec& run, const Binding& params,
                                   const std::string& source) {
  check_differentiable(params, source);
  LocalSensitivity out;
  out.params = params.names();
  out.point = params.values(run);
  out.indices = smooth_index_names();
  // Jet sizes 2 (the CG), 8 and 17 (all gains and the CG); unused slots stay zero.
  if (params.size() <= 2) {
    run_jet<2>(run, params, out);
  } else if (params.size() <= 8) {
    run_jet<8>(run, params, out);
  } else {
    run_jet<17>(run, params, out);
  }
  return out;
}

}  // namespace auvdx::tuning
