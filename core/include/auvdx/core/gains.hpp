#pragma once
/// \file gains.hpp
/// Controller gains of Appendix B, with units:
///  k_x, k_θ, k_ψ (A9)–(A11) and λ_1..3 (A34), (A43), (A54): 1/s;
///  Γ_1 (reaching margin ρ_1 of (A40)): N; Γ_2, Γ_3 (ρ_2, ρ_3 of (A51), (A61)): N·m
///  (Reading R10, core/MODEL.md);
///  β_1 (adaptive law f̂̇_u = S_1/β_1): m/N; β_2, β_3: rad/(N·m);
///  φ_u: m/s; φ_q, φ_r: rad/s (boundary layer of tanh(S_i/φ_i), Assumption 5).
#include <array>
#include <optional>
#include <string>

#include "auvdx/core/errors.hpp"

namespace auvdx {

template <class T>
struct Gains {
  T k_x, k_theta, k_psi;
  std::array<T, 3> lambda;
  std::array<T, 3> Gamma;
  std::array<T, 3> beta;
  std::array<T, 3> phi;

  template <class U>
  Gains<U> cast() const {
    Gains<U> g;
    g.k_x = U(k_x);
    g.k_theta = U(k_theta);
    g.k_psi = U(k_psi);
    for (int i = 0; i < 3; ++i) {
      g.lambda[i] = U(lambda[i]);
      g.Gamma[i] = U(Gamma[i]);
      g.beta[i] = U(beta[i]);
      g.phi[i] = U(phi[i]);
    }
    return g;
  }
};

/// A gain set as loaded from a gains file.
struct GainSet {
  std::string name;
  std::string source;
  Gains<double> gains{
      0.2, 1.0, 1.0, {0.1, 0.1, 0.1}, {1.0, 1.0, 1.0}, {1.0, 1.0, 1.0}, {0.05, 0.05, 0.05}};
};

/// Names of the 15 gains as used by search spaces and gains files (key without unit) and the
/// key with unit used in gains files, in a fixed order.
/// Role of a gain in the hand-tuning order of the heuristic tuner.
enum class GainRole { kKinematic, kSliding, kRobust, kAdaptive, kBoundaryLayer };

struct GainInfo {
  const char* name;      ///< e.g. "k_x", "lambda1", "Gamma2", "beta3", "phi_u"
  const char* file_key;  ///< e.g. "k_x_per_s"
  const char* unit;
  GainRole role;
  bool zero_allowed;          ///< Γ_i ≥ 0 (the others must be > 0)
  std::optional<double> def;  ///< default when a gains file omits it (φ: 0.05)
  /// Smallest allowed value when it is not 0: the gain must lie in [min, kGainMax]. With
  /// min = 0 the gain must be > 0 (or ≥ 0 when zero_allowed).
  double min = 0.0;
};
/// Largest value a gains file (or code) may give any gain.
inline constexpr double kGainMax = 1e7;
/// Reading R27 (core/MODEL.md): smallest β_i (adaptive laws f̂̇_i = S_i/β_i); below it 1/β_i
/// is a gain no fixed-step integration of the loop can follow.
inline constexpr double kBetaMin = 1e-6;
inline const std::array<GainInfo, 15> kGainInfo{{
    {"k_x", "k_x_per_s", "1/s", GainRole::kKinematic, false, {}},
    {"k_theta", "k_theta_per_s", "1/s", GainRole::kKinematic, false, {}},
    {"k_psi", "k_psi_per_s", "1/s", GainRole::kKinematic, false, {}},
    {"lambda1", "lambda1_per_s", "1/s", GainRole::kSliding, false, {}},
    {"lambda2", "lambda2_per_s", "1/s", GainRole::kSliding, false, {}},
    {"lambda3", "lambda3_per_s", "1/s", GainRole::kSliding, false, {}},
    {"Gamma1", "Gamma1_N", "N", GainRole::kRobust, true, {}},
    {"Gamma2", "Gamma2_N_m", "N m", GainRole::kRobust, true, {}},
    {"Gamma3", "Gamma3_N_m", "N m", GainRole::kRobust, true, {}},
    {"beta1", "beta1_m_per_N", "m/N", GainRole::kAdaptive, false, {}, kBetaMin},
    {"beta2", "beta2_rad_per_N_m", "rad/(N m)", GainRole::kAdaptive, false, {}, kBetaMin},
    {"beta3", "beta3_rad_per_N_m", "rad/(N m)", GainRole::kAdaptive, false, {}, kBetaMin},
    {"phi_u", "phi_u_m_s", "m/s", GainRole::kBoundaryLayer, false, 0.05},
    {"phi_q", "phi_q_rad_s", "rad/s", GainRole::kBoundaryLayer, false, 0.05},
    {"phi_r", "phi_r_rad_s", "rad/s", GainRole::kBoundaryLayer, false, 0.05},
}};

/// Checks one gain's value with the message of the gains-file loader: in [min, kGainMax]
/// when GainInfo::min > 0, else in (0, kGainMax] (or [0, kGainMax] when zero_allowed).
void check_gain(const std::string& source, std::size_t index, double value);

/// Gain by index into kGainInfo (0 ≤ i < 15, asserted).
template <class T>
T& gain_ref(Gains<T>& g, int i) {
  AUVDX_ASSERT(i >= 0 && i < static_cast<int>(kGainInfo.size()), "gain index out of range");
  switch (i) {
    case 0:
      return g.k_x;
    case 1:
      return g.k_theta;
    case 2:
      return g.k_psi;
    case 3:
    case 4:
    case 5:
      return g.lambda[i - 3];
    case 6:
    case 7:
    case 8:
      return g.Gamma[i - 6];
    case 9:
    case 10:
    case 11:
      return g.beta[i - 9];
    default:
      return g.phi[i - 12];
  }
}
template <class T>
const T& gain_ref(const Gains<T>& g, int i) {
  return gain_ref(const_cast<Gains<T>&>(g), i);
}

/// Index of a gain name in kGainInfo, or -1.
int gain_index(const std::string& name);

}  // namespace auvdx
