// deckland/estimation/vehicle_history.hpp — the vehicle's recent states, for latency.
//
// Images arrive 30-200 ms after their exposure. To place the pad in the world
// with the attitude and position the vehicle had *when the image was taken*,
// the host's vehicle states (its autopilot's estimate) are kept in a short
// fixed-capacity history and interpolated at the exposure time.
//
// Frames: position and velocity in world NED (m, m/s); attitude
// world_q_body (FRD body, Hamilton). Times in s.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>

#include "deckland/core/magnitude.hpp"
#include "deckland/core/ring_buffer.hpp"
#include "deckland/core/so3.hpp"
#include "deckland/core/status.hpp"
#include "deckland/core/time.hpp"
#include "deckland/core/types.hpp"

namespace deckland {

template <typename Scalar_ = double>
struct VehicleState {
  using Scalar = Scalar_;
  TimeS t = 0.0;                                         ///< s
  Vec3<Scalar> p_world_m = Vec3<Scalar>::Zero();         ///< NED position
  Vec3<Scalar> v_world_mps = Vec3<Scalar>::Zero();       ///< NED velocity
  Quat<Scalar> world_q_body = Quat<Scalar>::Identity();  ///< attitude (FRD in NED)
  /// NED acceleration (m/s^2, kinematic: gravity excluded) if the autopilot
  /// provides it (PX4: vehicle_local_position ax, ay, az); NaN = unknown.
  Vec3<Scalar> a_world_mps2 = Vec3<Scalar>::Constant(std::numeric_limits<Scalar>::quiet_NaN());
};

/// Checks a state from the host: finite fields, magnitudes a vehicle can have
/// (|position| components under kMaxCoordinateM, |velocity| under
/// kMaxSpeedMps, core/magnitude.hpp: beyond them, interpolating or
/// extrapolating two states could overflow to a non-finite setpoint) and a
/// unit quaternion (is_unit_quaternion, core/so3.hpp), which it normalises
/// (normalize_unit_quaternion); an acceleration with any non-finite component
/// becomes unknown (all NaN). Returns NonFinite, TimeNonFinite,
/// InvalidArgument, InvalidRotation or Ok.
template <typename Scalar>
[[nodiscard]] inline Status sanitize(VehicleState<Scalar>& s) noexcept {
  if (!std::isfinite(s.t)) return Status::TimeNonFinite;
  if (!s.p_world_m.allFinite() || !s.v_world_mps.allFinite() || !s.world_q_body.coeffs().allFinite()) {
    return Status::NonFinite;
  }
  if (!components_below(s.p_world_m, kMaxCoordinateM) || !components_below(s.v_world_mps, kMaxSpeedMps)) {
    return Status::InvalidArgument;
  }
  if (!normalize_unit_quaternion(s.world_q_body)) return Status::InvalidRotation;
  if (!s.a_world_mps2.allFinite()) s.a_world_mps2.setConstant(std::numeric_limits<Scalar>::quiet_NaN());
  return Status::Ok;
}

template <typename Scalar_ = double, std::size_t Capacity_ = 128>
class VehicleHistory {
 public:
  using Scalar = Scalar_;
  using State = VehicleState<Scalar>;
  static constexpr std::size_t Capacity = Capacity_;

  /// `max_extrapolation_s`: how far past the newest state `at()` may look
  /// ahead (using the newest velocity) before answering TimeInFuture.
  explicit VehicleHistory(double max_extrapolation_s = 0.1) noexcept : max_extrapolation_s_(max_extrapolation_s) {}

  /// Appends a state. Rejected (history unchanged): TimeNonFinite, NonFinite,
  /// InvalidArgument (a magnitude beyond kMaxCoordinateM or kMaxSpeedMps), InvalidRotation,
  /// TimeOutOfOrder, TimeRepeated.
  [[nodiscard]] Status push(State s) noexcept {
    const Status v = sanitize(s);
    if (v != Status::Ok) return v;
    if (!buf_.empty()) {
      const Status o = check_stamp_order(s.t, buf_.newest().t);
      if (o != Status::Ok) return o;
    }
    buf_.push(s);
    return Status::Ok;
  }

  /// The state at time t: interpolated (position and velocity linearly,
  /// attitude by slerp) between the two held states around t, or
  /// extrapolated from the newest by up to max_extrapolation_s. Returns
  /// NotInitialized, TimeNonFinite, TimeTooOld (before the oldest held
  /// state), TimeInFuture, or Ok.
  [[nodiscard]] Status at(TimeS t, State& out) const noexcept {
    if (buf_.empty()) return Status::NotInitialized;
    if (!std::isfinite(t)) return Status::TimeNonFinite;
    const State& newest = buf_.newest();
    if (t >= newest.t) {
      const double dt = t - newest.t;
      if (dt > max_extrapolation_s_) return Status::TimeInFuture;
      out = newest;
      out.t = t;
      out.p_world_m += Scalar(dt) * newest.v_world_mps;
      return Status::Ok;
    }
    if (t < buf_.oldest().t) return Status::TimeTooOld;
    // binary search for the last state with time <= t
    std::size_t lo = 0, hi = buf_.size() - 1;  // buf_[lo].t <= t < buf_[hi].t
    while (hi - lo > 1) {
      const std::size_t mid = (lo + hi) / 2;
      if (buf_[mid].t <= t) lo = mid; else hi = mid;
    }
    const State& a = buf_[lo];
    const State& b = buf_[hi];
    const Scalar u = Scalar((t - a.t) / (b.t - a.t));
    out.t = t;
    out.p_world_m = a.p_world_m + u * (b.p_world_m - a.p_world_m);
    out.v_world_mps = a.v_world_mps + u * (b.v_world_mps - a.v_world_mps);
    out.a_world_mps2 = a.a_world_mps2 + u * (b.a_world_mps2 - a.a_world_mps2);  // NaN stays NaN
    out.world_q_body = a.world_q_body.slerp(u, b.world_q_body).normalized();
    return Status::Ok;
  }

  [[nodiscard]] bool empty() const noexcept { return buf_.empty(); }
  [[nodiscard]] std::size_t size() const noexcept { return buf_.size(); }
  [[nodiscard]] const State& newest() const noexcept { return buf_.newest(); }
  [[nodiscard]] const State& oldest() const noexcept { return buf_.oldest(); }
  void clear() noexcept { buf_.clear(); }

 private:
  RingBuffer<State, Capacity> buf_;
  double max_extrapolation_s_;
};

}  // namespace deckland
