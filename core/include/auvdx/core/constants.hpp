#pragma once
/// \file constants.hpp
/// Mathematical constants used across auvdx (no π literals elsewhere).
#include <numbers>

namespace auvdx {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
inline constexpr double kHalfPi = 0.5 * std::numbers::pi;

/// Wraps an angle to (−π, π].
double wrap_angle(double a);

}  // namespace auvdx
