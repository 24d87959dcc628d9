// deckland/control/circle_search.hpp — expanding-circle search (paper Sec. 3.4.2, Eqs. 12-14).
//
// Frames and units: NED world, horizontal plane (x north, y east), m, m/s, rad, s. The angle phi of a
// point on a circle is its NED bearing from the centre (0 = north, +pi/2 = east); "clockwise" is seen
// from above, i.e. phi increasing.
//
// The paper flies p*(t) = c + R (cos(v_s (t - t0) / R), sin(v_s (t - t0) / R)) (Eqs. 12-13) until
// t - t0 reaches 2 pi R / v_s (Eq. 14), then sets R += 0.5 m and t0 = t. With the centre fixed, the
// bigger circle starts 0.5 m further out at the same angle: the setpoint jumps radially by 0.5 m at
// every change (and by R at the start, from the vehicle at the centre to the first circle).
//
// deckland keeps the paper's circles and makes the path continuous by ramping the radius: each loop
// is flown at constant radius R_k = min(R + k * step, R_max) except its last `transition_angle_rad`,
// where the radius rises to R_{k+1} along a smoothstep in angle (zero radial speed at both ends, so
// the velocity is continuous too). Moving the centre instead (keeping the phase) would make every
// circle tangent to the same point and the search lopsided. The entry is ramped the same way, over
// the first transition angle, from the vehicle's own distance to the centre (starting at its bearing)
// to R, with an ease-out (non-zero radial speed at the start, so a vehicle at the centre moves off at
// once). The angle advances so that the path speed is exactly v_s: dphi/dt = v_s / sqrt(r^2 + r'^2)
// (midpoint rule on substeps of at most 2 cm of path). On the constant-radius part this is Eqs. 12-13
// exactly; a loop completes when its angle reaches 2 pi, which is Eq. 14's condition on the
// constant-radius part, and t0 is then set to the current time (loop_start_time()).
#pragma once

#include <algorithm>
#include <cmath>

#include "deckland/core/frames.hpp"
#include "deckland/core/magnitude.hpp"
#include "deckland/core/status.hpp"
#include "deckland/core/time.hpp"
#include "deckland/core/types.hpp"

namespace deckland {

template <typename Scalar_ = double>
struct CircleSearchParams {
  using Scalar = Scalar_;
  Scalar initial_radius_m = Scalar(2.0);   ///< m, R of the first circle (the paper gives no value)
  Scalar speed_mps = Scalar(1.0);          ///< m/s, v_s, path speed
  Scalar radius_step_m = Scalar(0.5);      ///< m, growth after each full circle (paper: 0.5 m)
  Scalar max_radius_m = Scalar(20.0);      ///< m, the radius stops growing here (exhausted())
  Scalar transition_angle_rad = Scalar(kPi<double> / 2);  ///< rad, angle over which the radius ramps, in (0, pi]
  bool clockwise = true;                   ///< seen from above (NED bearing increasing)
  TimeS max_dt_s = 0.5;                    ///< s, a longer step advances only this much (TimeGap)

  /// nullptr when every field is fine, else the name of the first bad one.
  [[nodiscard]] const char* validate() const noexcept {
    const auto pos = [](Scalar v) { return std::isfinite(v) && v > Scalar(0); };
    if (!pos(initial_radius_m)) return "initial_radius_m";
    if (!pos(speed_mps) || speed_mps > Scalar(20)) return "speed_mps";
    if (!std::isfinite(radius_step_m) || radius_step_m < Scalar(0)) return "radius_step_m";
    if (!pos(max_radius_m) || max_radius_m < initial_radius_m) return "max_radius_m";
    if (!pos(transition_angle_rad) || transition_angle_rad > kPi<Scalar>) return "transition_angle_rad";
    if (!std::isfinite(max_dt_s) || !(max_dt_s > 0.0) || max_dt_s > 10.0) return "max_dt_s";
    return nullptr;
  }
};

/// Eqs. 12-13: the paper's point on a circle of radius R about `centre_xy` after `tau_s` = t - t0 at
/// speed v_s (NED, angle from north toward east). CircleSearch does not call it (it integrates the
/// angle to ramp the radius between circles); on a circle's constant-radius part its setpoint is this
/// point, which the test CircleSearch.ConstantRadiusPartIsEqs12And13 holds it to.
template <typename Scalar>
[[nodiscard]] inline Vec2<Scalar> circle_point_eq12_13(const Vec2<Scalar>& centre_xy, Scalar radius_m,
                                                      Scalar speed_mps, Scalar tau_s) noexcept {
  const Scalar a = speed_mps / radius_m * tau_s;
  return centre_xy + radius_m * Vec2<Scalar>(std::cos(a), std::sin(a));
}

/// Eq. 14: true while the current circle is not complete, (t - t0) < 2 pi R / v_s.
template <typename Scalar>
[[nodiscard]] constexpr bool circle_continues_eq14(Scalar tau_s, Scalar radius_m, Scalar speed_mps) noexcept {
  return tau_s < Scalar(2) * kPi<Scalar> * radius_m / speed_mps;
}

template <typename Scalar>
struct CircleSearchOutput {
  Vec2<Scalar> p_xy_sp_m = Vec2<Scalar>::Zero();   ///< NED horizontal setpoint (always finite)
  Vec2<Scalar> v_xy_ff_mps = Vec2<Scalar>::Zero();  ///< NED velocity along the path (feed-forward), |v| = v_s
  Scalar radius_m = Scalar(0);                      ///< current radius
  int loop = 0;                                     ///< index of the current circle (0 first)
  bool exhausted = false;                           ///< the radius reached max_radius_m
  Status status = Status::Ok;
};

template <typename Scalar_ = double>
class CircleSearch {
 public:
  using Scalar = Scalar_;
  using Params = CircleSearchParams<Scalar>;
  using Output = CircleSearchOutput<Scalar>;

  explicit CircleSearch(const Params& params = Params()) noexcept
      : params_(params), params_ok_(params.validate() == nullptr) {}
  [[nodiscard]] Status set_params(const Params& params) noexcept {
    if (params.validate() != nullptr) return Status::InvalidParams;
    params_ = params;
    params_ok_ = true;
    active_ = false;
    return Status::Ok;
  }
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// Starts a search about `centre_xy` (the last known pad position if the pad was lost while
  /// landing) from the vehicle at `vehicle_xy` (NED, m): the first setpoint is the vehicle's position.
  /// InvalidParams / TimeNonFinite / NonFinite / InvalidArgument (a coordinate of kMaxCoordinateM
  /// or more, where the radius could overflow to a non-finite setpoint) leave the search inactive.
  [[nodiscard]] Status start(TimeS t, const Vec2<Scalar>& centre_xy, const Vec2<Scalar>& vehicle_xy) noexcept {
    active_ = false;
    if (!params_ok_) return Status::InvalidParams;
    if (!std::isfinite(t)) return Status::TimeNonFinite;
    if (!centre_xy.allFinite() || !vehicle_xy.allFinite()) return Status::NonFinite;
    if (!components_below(centre_xy, kMaxCoordinateM) || !components_below(vehicle_xy, kMaxCoordinateM))
      return Status::InvalidArgument;
    centre_ = centre_xy;
    const Vec2<Scalar> rel = vehicle_xy - centre_xy;
    r0_ = rel.norm();
    phi0_ = r0_ > Scalar(1e-3) ? std::atan2(rel.y(), rel.x()) : Scalar(0);
    theta_ = Scalar(0);
    loop_ = 0;
    t_ = t;
    t_loop_start_ = t;
    active_ = true;
    return Status::Ok;
  }
  /// Paper form: centred on the vehicle's position at search start.
  [[nodiscard]] Status start_at_vehicle(TimeS t, const Vec2<Scalar>& vehicle_xy) noexcept {
    return start(t, vehicle_xy, vehicle_xy);
  }
  void stop() noexcept { active_ = false; }
  [[nodiscard]] bool active() const noexcept { return active_; }

  /// Advances the search to `t` and returns the setpoint. NotInitialized before start() (zero
  /// setpoint); TimeNonFinite / TimeOutOfOrder hold the last setpoint; TimeRepeated returns it again;
  /// TimeGap advances by max_dt_s only.
  [[nodiscard]] Output step(TimeS t) noexcept {
    if (!active_) {
      Output out;
      out.status = params_ok_ ? Status::NotInitialized : Status::InvalidParams;
      return out;
    }
    Status s = Status::Ok;
    TimeS dt = 0.0;
    if (!std::isfinite(t)) {
      s = Status::TimeNonFinite;
    } else if (t < t_) {
      s = Status::TimeOutOfOrder;
    } else {
      if (t == t_) s = Status::TimeRepeated;
      dt = t - t_;
      if (dt > params_.max_dt_s) {
        dt = params_.max_dt_s;
        s = Status::TimeGap;
      }
      t_ = t;
      advance(static_cast<Scalar>(dt));
    }
    Output out = current();
    out.status = s;
    return out;
  }

  /// The setpoint at the current state (no advance).
  [[nodiscard]] Output current() const noexcept {
    Output out;
    if (!active_) {
      out.status = Status::NotInitialized;
      return out;
    }
    Scalar dr = Scalar(0);
    const Scalar r = radius_at(loop_, theta_, &dr);
    const Scalar sigma = params_.clockwise ? Scalar(1) : Scalar(-1);
    const Scalar phi = phi0_ + sigma * theta_;
    const Vec2<Scalar> u(std::cos(phi), std::sin(phi));
    const Vec2<Scalar> tangent(-u.y(), u.x());
    out.p_xy_sp_m = centre_ + r * u;
    const Scalar rate = params_.speed_mps / path_metric(r, dr);  // dtheta/dt
    out.v_xy_ff_mps = rate * (dr * u + sigma * r * tangent);
    out.radius_m = r;
    out.loop = loop_;
    out.exhausted = loop_radius(loop_) >= params_.max_radius_m;
    return out;
  }

  [[nodiscard]] const Vec2<Scalar>& centre() const noexcept { return centre_; }
  /// t0 of Eqs. 12-14: when the current circle started.
  [[nodiscard]] TimeS loop_start_time() const noexcept { return t_loop_start_; }
  /// Radius of the constant part of loop k: min(R + k step, R_max).
  [[nodiscard]] Scalar loop_radius(int k) const noexcept {
    return std::min(params_.initial_radius_m + static_cast<Scalar>(k) * params_.radius_step_m, params_.max_radius_m);
  }

 private:
  static constexpr Scalar kTwoPi = Scalar(2) * kPi<Scalar>;
  static constexpr Scalar kMaxSubstepM = Scalar(0.02);
  static constexpr int kMaxSubsteps = 512;

  static Scalar path_metric(Scalar r, Scalar dr) noexcept {
    return std::max(std::sqrt(r * r + dr * dr), Scalar(1e-6));
  }

  /// Radius at angle theta of loop k, and dr/dtheta.
  Scalar radius_at(int k, Scalar theta, Scalar* dr) const noexcept {
    const Scalar tb = params_.transition_angle_rad;
    const Scalar rk = loop_radius(k);
    if (k == 0 && theta < tb) {  // entry: ease-out from r0 to R
      const Scalar u = theta / tb;
      *dr = (rk - r0_) * (Scalar(2) - Scalar(2) * u) / tb;
      return r0_ + (rk - r0_) * u * (Scalar(2) - u);
    }
    const Scalar start = kTwoPi - tb;
    if (theta > start) {  // transition to the next loop's radius: smoothstep
      const Scalar u = std::min((theta - start) / tb, Scalar(1));
      const Scalar dR = loop_radius(k + 1) - rk;
      *dr = dR * Scalar(6) * u * (Scalar(1) - u) / tb;
      return rk + dR * u * u * (Scalar(3) - Scalar(2) * u);
    }
    *dr = Scalar(0);
    return rk;
  }

  Scalar theta_rate(int k, Scalar theta) const noexcept {
    Scalar dr = Scalar(0);
    const Scalar r = radius_at(k, theta, &dr);
    return Scalar(1) / path_metric(r, dr);  // dtheta per metre of path
  }

  void advance(Scalar dt) noexcept {
    const Scalar path = params_.speed_mps * dt;
    if (!(path > Scalar(0))) return;
    const int n = std::clamp(static_cast<int>(std::ceil(path / kMaxSubstepM)), 1, kMaxSubsteps);
    const Scalar ds = path / static_cast<Scalar>(n);
    for (int i = 0; i < n; ++i) {
      const Scalar half = Scalar(0.5) * ds * theta_rate(loop_, theta_);
      theta_ += ds * theta_rate(loop_, std::min(theta_ + half, kTwoPi));
      if (theta_ >= kTwoPi) {  // Eq. 14: the circle is complete; the next, bigger one starts here
        theta_ -= kTwoPi;
        ++loop_;
        t_loop_start_ = t_;
        if (loop_ > 1000000) loop_ = 1000000;  // the radius is long saturated by then
      }
    }
  }

  Params params_;
  bool params_ok_ = true;
  bool active_ = false;
  Vec2<Scalar> centre_ = Vec2<Scalar>::Zero();
  Scalar r0_ = Scalar(0);      ///< m, vehicle distance from the centre at start
  Scalar phi0_ = Scalar(0);    ///< rad, bearing of the start point
  Scalar theta_ = Scalar(0);   ///< rad, angle travelled in the current loop, [0, 2 pi)
  int loop_ = 0;
  TimeS t_ = 0.0;
  TimeS t_loop_start_ = 0.0;
};

}  // namespace deckland
