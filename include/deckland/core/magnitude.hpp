// deckland/core/magnitude.hpp — the largest coordinates and speeds deckland accepts from a host.
//
// A finite input can still be absurd: a vehicle state at 1e308 m interpolates to an infinite
// setpoint, a search centre at 1e300 m overflows its radius. Every entry point that takes a world
// coordinate or a speed from the host refuses, with InvalidArgument, a component at or beyond these
// bounds (a local NED frame spans far less, and no vehicle flies that fast).
#pragma once

#include <Eigen/Core>

namespace deckland {

/// m: no component of a world (NED) coordinate from the host reaches this.
inline constexpr double kMaxCoordinateM = 1e7;
/// m/s: no component of a velocity from the host reaches this.
inline constexpr double kMaxSpeedMps = 1e3;

/// True when every component of `v` is strictly inside (-bound, bound); false for a non-finite one.
template <typename Derived>
[[nodiscard]] inline bool components_below(const Eigen::MatrixBase<Derived>& v, double bound) noexcept {
  using Scalar = typename Derived::Scalar;
  return v.allFinite() && v.cwiseAbs().maxCoeff() < Scalar(bound);
}

}  // namespace deckland
