#pragma once
/// \file disturbance.hpp
/// Disturbances f(t) = [f_u, f_v, f_w, f_q, f_r] (N, N, N, N·m, N·m) entering the plant as
/// M ν̇ = F + τ + f(t). Per channel a constant plus a sum of sinusoids; (25) is the bundled
/// preset (data/disturbances/eq25.yaml). `scale` multiplies every channel (for sweeps).
#include <array>
#include <string>

#include "auvdx/core/trajectory.hpp"
#include "auvdx/core/vehicle.hpp"

namespace auvdx {

struct Disturbance {
  std::string kind = "zero";        ///< "zero", "constant" or "sinusoidal"
  std::array<Signal, 5> channel{};  ///< u, v, w, q, r
  double scale = 1.0;

  Vec5d eval(double t) const;
};

}  // namespace auvdx
