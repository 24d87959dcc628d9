// deckland/estimation/pad_tracker.hpp — the pad's horizontal motion and heading.
//
// A Kalman filter on the pad centre's horizontal position, velocity and
// acceleration in world NED (a Singer model per axis, estimation/singer.hpp),
// fed by vision (vision/pad_in_world.hpp) at each image's exposure time, and
// a constant-rate filter on the pad's yaw. It gives what deckland feeds
// forward: the vessel drifts, transits and yaws, and a small hull also rides
// the waves' orbits (~0.2 m rms at sea state 3), which a position loop can
// only follow with the pad's velocity *and* acceleration fed forward. It
// also gives a pad position for any present time when the latest image is
// 30-200 ms old or vision drops for a moment.
//
// Frames and units: NED, m, m/s, m/s^2, rad. The state lives at the last
// accepted exposure time; the *_at(t) queries extrapolate without changing it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "deckland/core/covariance.hpp"
#include "deckland/core/frames.hpp"
#include "deckland/core/status.hpp"
#include "deckland/core/time.hpp"
#include "deckland/core/types.hpp"
#include "deckland/estimation/singer.hpp"
#include "deckland/vision/pad_in_world.hpp"

namespace deckland {

template <typename Scalar_ = double>
struct PadTrackerParams {
  using Scalar = Scalar_;
  /// Stationary sd of the pad's horizontal acceleration, m/s^2. The waves'
  /// orbital motion is broadband (short waves ride on long ones); 1.0 with a
  /// 0.7 s correlation time follows it best at sea states 3-4 (measured on
  /// sim::VesselMotion with 1-3 cm measurement noise at 20 Hz).
  Scalar accel_sd_mps2 = Scalar(1.0);
  Scalar accel_tau_s = Scalar(0.7);         ///< its correlation time, s
  Scalar yaw_accel_sd_radps2 = Scalar(0.05);  ///< white yaw acceleration, rad/s^2
  Scalar min_position_sd_m = Scalar(0.01);  ///< floor on a measurement's position sd, m
  Scalar yaw_sd_rad = Scalar(0.03);         ///< sd of a measured pad yaw, rad
  Scalar initial_velocity_sd_mps = Scalar(1.0);  ///< sd of the velocity at initialisation
  Scalar gate_nis = Scalar(13.8);           ///< chi-square gate on the position, 2 dof (99.9 %)
  Scalar yaw_gate_nis = Scalar(10.8);       ///< chi-square gate on the heading, 1 dof (99.9 %)
  int reinit_after = 5;                     ///< consecutive gate rejections that re-initialise (position; yaw alike)
  double max_gap_s = 3.0;                   ///< longer without a measurement: re-initialise, s
  /// s: for this long after a position is fused, and until another one is, the track also carries its
  /// state without that position (propagated alongside). A position the gate then refuses, that this
  /// state lets through and explains better than it explained the fused one (NIS + ln det S smaller:
  /// the likelihood ratio of "the fused one was wrong" to "this one is"), replaces it: the fused one is
  /// retracted and this one fused (Ok; counted in retractions()). The position so fused is not
  /// retractable itself; the heading is not retracted. Traced from the fault campaign's seed 9013: in
  /// the hold 0.2 m over the deck, one single-tag pose 7 cm off (a planar-pose flip) was fused, turned
  /// the track's velocity by 0.35 m/s, and the two true poses after it failed the gate; the camera
  /// then lost the pad and the coast carried the estimate away from the pad at 0.8 m/s while a gust
  /// blew the vehicle onto the roll-bar. 0: off.
  double retract_window_s = 0.15;

  [[nodiscard]] const char* validate() const noexcept {
    auto pos = [](Scalar v) { return std::isfinite(v) && v > Scalar(0); };
    if (!pos(accel_sd_mps2)) return "accel_sd_mps2";
    if (!pos(accel_tau_s)) return "accel_tau_s";
    if (!pos(yaw_accel_sd_radps2)) return "yaw_accel_sd_radps2";
    if (!pos(min_position_sd_m)) return "min_position_sd_m";
    if (!pos(yaw_sd_rad)) return "yaw_sd_rad";
    if (!pos(initial_velocity_sd_mps)) return "initial_velocity_sd_mps";
    if (!pos(gate_nis)) return "gate_nis";
    if (!pos(yaw_gate_nis)) return "yaw_gate_nis";
    if (reinit_after < 1) return "reinit_after";
    if (!(std::isfinite(max_gap_s) && max_gap_s > 0.0)) return "max_gap_s";
    if (!(std::isfinite(retract_window_s) && retract_window_s >= 0.0 && retract_window_s <= 60.0))
      return "retract_window_s";
    return nullptr;
  }
};

template <typename Scalar_ = double>
class PadTracker {
 public:
  using Scalar = Scalar_;
  using Params = PadTrackerParams<Scalar>;
  using Vec6s = Vec6<Scalar>;
  using Mat6s = Mat6<Scalar>;
  // state order: north, east, v_north, v_east, a_north, a_east

  static constexpr Scalar kMaxPositionM = Scalar(1e6);   ///< m, largest |north|, |east| accepted
  static constexpr Scalar kMaxVarianceM2 = Scalar(1e6);  ///< m^2, largest position variance accepted

  /// Params that fail validate() are kept aside: every update() then answers
  /// InvalidParams and the queries return the (zero) initial state, finite.
  explicit PadTracker(const Params& p = {}) noexcept : p_(p), params_ok_(p.validate() == nullptr) {}

  [[nodiscard]] const Params& params() const noexcept { return p_; }
  /// False when the constructor's Params failed validate().
  [[nodiscard]] bool params_ok() const noexcept { return params_ok_; }

  void reset() noexcept {
    initialised_ = false;
    rejections_ = yaw_rejections_ = 0;
    alt_valid_ = false;
  }

  /// Fuses one vision measurement. Returns Ok, Reinitialized (first one,
  /// after a gap or after reinit_after rejections), GateRejected (the track
  /// predicted to the stamp, not corrected), or, with the tracker unchanged:
  /// InvalidParams (see params_ok()), TimeNonFinite, NonFinite (a NaN/Inf in
  /// the position, the covariance or the yaw), InvalidArgument (cov_e_world
  /// not a covariance: not symmetric, or not positive semi-definite — a
  /// negative variance would turn the gate's NIS negative and pass anything),
  /// TimeOutOfOrder or TimeRepeated; InvalidArgument also for a horizontal
  /// position beyond kMaxPositionM or a variance beyond kMaxVarianceM2. The heading has its own gate (1 dof,
  /// 99.9 %), checked first: a refused heading refuses the whole pose
  /// (GateRejected; the position's rejection count is not advanced, so a
  /// pose with a wrong heading seeds no restart unless reinit_after headings
  /// in a row were refused). The reinit_after-th refusal in a row goes on to
  /// the position gate: taken there, the yaw restarts on its heading; refused,
  /// it counts as a position rejection (a jump of both, e.g. of the host's
  /// own yaw, restarts after 2 reinit_after - 1 frames). A heading the gate
  /// takes ends the run (consecutive_yaw_rejections()).
  [[nodiscard]] Status update(const PadInWorld<Scalar>& m) noexcept {
    if (!params_ok_) return Status::InvalidParams;
    if (!std::isfinite(m.t_exposure)) return Status::TimeNonFinite;
    if (!m.p_pad_world_m.allFinite() || !m.cov_e_world.allFinite() || !std::isfinite(m.pad_yaw_rad)) {
      return Status::NonFinite;
    }
    if (!is_covariance(m.cov_e_world)) return Status::InvalidArgument;
    // A pad 1,000 km away or known to worse than 1 km is no measurement, and its squares
    // overflowed the filter (the fuzzer's 3e267 m with a 1e227 m^2 variance)
    if (!(m.p_pad_world_m.template head<2>().cwiseAbs().maxCoeff() <= kMaxPositionM) ||
        !(m.cov_e_world.diagonal().maxCoeff() <= kMaxVarianceM2)) {
      return Status::InvalidArgument;
    }
    if (initialised_) {
      const Status o = check_stamp_order(m.t_exposure, t_);
      if (o != Status::Ok) return o;
    }
    Mat2<Scalar> R = m.cov_e_world.template topLeftCorner<2, 2>();
    symmetrize(R);
    R.diagonal().array() += p_.min_position_sd_m * p_.min_position_sd_m;
    const Vec2<Scalar> z = m.p_pad_world_m.template head<2>();
    if (!initialised_ || m.t_exposure - t_ > p_.max_gap_s) {
      initialise(m, R);
      return Status::Reinitialized;
    }
    predict(Scalar(m.t_exposure - t_));
    t_ = m.t_exposure;
    alt_valid_ = alt_current();
    // The heading first: a pose whose heading the gate refuses is wrong as a whole (a tag's
    // corners in the wrong order turn it by 90 deg and carry the pad centre along the tag's
    // lever arm), so it moves nothing and is no seed for a restart. A heading the gate takes ends
    // the run of refusals, whatever the position gate then says; the reinit_after-th refusal in a
    // row goes on to the position gate (the heading track is then the one in doubt).
    const Scalar y_innov = wrap_angle<Scalar>(m.pad_yaw_rad - yaw_);
    const Scalar s_yaw = Py_(0, 0) + p_.yaw_sd_rad * p_.yaw_sd_rad;
    const bool heading_ok = y_innov * y_innov / s_yaw <= p_.yaw_gate_nis;
    if (heading_ok) {
      yaw_rejections_ = 0;
    } else if (yaw_rejections_ + 1 < p_.reinit_after) {
      ++yaw_rejections_;
      return Status::GateRejected;
    }
    Eigen::Matrix<Scalar, 2, 6> H = Eigen::Matrix<Scalar, 2, 6>::Zero();
    H(0, 0) = H(1, 1) = Scalar(1);
    Innovation in = innovation(x_, P_, z, R);
    const Scalar nis = in.nis;
    bool retracting = false;
    if (!(nis <= p_.gate_nis) && alt_valid_) {
      // (retract_window_s) the state without the last fused position, against this one
      const Innovation alt = innovation(x_alt_, P_alt_, z, R);
      if (alt.nis <= p_.gate_nis && alt.nis + std::log(alt.S.determinant()) < suspect_score_) {
        take_alt();
        in = alt;
        retracting = true;
      }
    }
    if (!retracting && !(nis <= p_.gate_nis)) {
      if (++rejections_ >= p_.reinit_after) {
        // The pad really is there (a jump of the host's own estimate, say):
        // restart on it, keeping its motion (the vessel's velocity did not jump).
        const Vec6s x_old = x_;
        const Mat6s P_old = P_;
        initialise(m, R);
        x_.template tail<4>() = x_old.template tail<4>();
        P_.template bottomRightCorner<4, 4>() = P_old.template bottomRightCorner<4, 4>();
        P_.template block<2, 2>(2, 2).diagonal().array() += Scalar(0.04);
        return Status::Reinitialized;
      }
      return Status::GateRejected;
    }
    rejections_ = 0;
    if (!retracting && p_.retract_window_s > 0.0) {
      x_alt_ = x_;
      P_alt_ = P_;
      suspect_score_ = nis + std::log(in.S.determinant());
      t_suspect_ = t_;
      alt_valid_ = true;
    }
    const Eigen::Matrix<Scalar, 6, 2> K = P_ * H.transpose() * in.S_inv;
    x_ += K * in.y;
    const Mat6s I_KH = Mat6s::Identity() - K * H;
    P_ = I_KH * P_ * I_KH.transpose() + K * R * K.transpose();  // Joseph form
    symmetrize(P_);
    // yaw (wrapped innovation)
    if (heading_ok) {
      const Vec2<Scalar> Ky = Py_.col(0) / s_yaw;
      yaw_ = wrap_angle<Scalar>(yaw_ + Ky(0) * y_innov);
      yaw_rate_ += Ky(1) * y_innov;
      const Mat2<Scalar> IKH = Mat2<Scalar>::Identity() - Ky * Vec2<Scalar>(1, 0).transpose();
      Py_ = IKH * Py_ * IKH.transpose() + Ky * Ky.transpose() * (p_.yaw_sd_rad * p_.yaw_sd_rad);
      symmetrize(Py_);
    } else {
      // As the position: a yaw the gate keeps refusing is the track's error, not the
      // measurements' (one wrong heading accepted after a gap can leave a yaw rate that
      // carries the track away, and a gate alone would then refuse every true heading).
      initialise_yaw(m.pad_yaw_rad);
    }
    return Status::Ok;
  }

  [[nodiscard]] bool initialised() const noexcept { return initialised_; }
  [[nodiscard]] TimeS last_update_s() const noexcept { return t_; }
  /// Horizontal pad position (north, east), extrapolated to t by the model.
  [[nodiscard]] Vec2<Scalar> position_at(TimeS t) const noexcept { return extrapolate(t).template head<2>(); }
  [[nodiscard]] Vec2<Scalar> velocity_at(TimeS t) const noexcept { return extrapolate(t).template segment<2>(2); }
  [[nodiscard]] Vec2<Scalar> acceleration_at(TimeS t) const noexcept { return extrapolate(t).template tail<2>(); }
  /// At the last measurement.
  [[nodiscard]] Vec2<Scalar> velocity() const noexcept { return x_.template segment<2>(2); }
  [[nodiscard]] Vec2<Scalar> acceleration() const noexcept { return x_.template tail<2>(); }
  [[nodiscard]] Scalar yaw_at(TimeS t) const noexcept { return wrap_angle<Scalar>(yaw_ + clamp_dt(t) * yaw_rate_); }
  [[nodiscard]] Scalar yaw_rate() const noexcept { return yaw_rate_; }
  /// Covariance of [north, east, v_north, v_east, a_north, a_east].
  [[nodiscard]] const Mat6s& covariance() const noexcept { return P_; }
  [[nodiscard]] int consecutive_rejections() const noexcept { return rejections_; }
  /// Consecutive headings the yaw gate refused; the reinit_after-th re-initialises the yaw on it.
  [[nodiscard]] int consecutive_yaw_rejections() const noexcept { return yaw_rejections_; }
  /// Fused positions retracted so far (Params::retract_window_s), by update() or retract_last().
  [[nodiscard]] std::uint32_t retractions() const noexcept { return retractions_; }
  /// Retract the last fused position, as update() does on a contradicting one: go back to the state
  /// without it (propagated to last_update_s()), if the track still holds it (Params::retract_window_s
  /// after it, before another position was fused, and before a restart); the heading stays. For a
  /// track fed what another one took, which retracted it (LandingController's feed-forward track).
  /// Ok; NotInitialized with no such state (nothing changes).
  [[nodiscard]] Status retract_last() noexcept {
    if (!initialised_ || !alt_current()) return Status::NotInitialized;
    take_alt();
    return Status::Ok;
  }

 private:
  // Extrapolation is bounded to max_gap_s: beyond it nothing is known anyway.
  // With invalid Params nothing is extrapolated (the model would not be finite).
  [[nodiscard]] Scalar clamp_dt(TimeS t) const noexcept {
    if (!params_ok_ || !std::isfinite(t)) return Scalar(0);
    return Scalar(std::clamp(t - t_, 0.0, p_.max_gap_s));
  }
  // The state without the last fused position is held, and t_ is within retract_window_s of that position.
  [[nodiscard]] bool alt_current() const noexcept { return alt_valid_ && t_ - t_suspect_ <= p_.retract_window_s; }
  // Retract the last fused position: back to the state without it (counted in retractions()).
  void take_alt() noexcept {
    x_ = x_alt_;
    P_ = P_alt_;
    alt_valid_ = false;
    ++retractions_;
  }
  // A position z (covariance R) against a state (x, P): its innovation, the innovation covariance
  // (positive definite: R is, after the floor), its inverse and the NIS.
  struct Innovation {
    Vec2<Scalar> y;
    Mat2<Scalar> S, S_inv;
    Scalar nis;
  };
  [[nodiscard]] static Innovation innovation(const Vec6s& x, const Mat6s& P, const Vec2<Scalar>& z,
                                             const Mat2<Scalar>& R) noexcept {
    Innovation in;
    in.y = z - x.template head<2>();
    in.S = P.template topLeftCorner<2, 2>() + R;
    in.S_inv = in.S.inverse();
    in.nis = in.y.dot(in.S_inv * in.y);
    return in;
  }
  [[nodiscard]] Vec6s extrapolate(TimeS t) const noexcept {
    const Scalar dt = clamp_dt(t);
    if (!(dt > Scalar(0))) return x_;
    Mat3<Scalar> F, Q;
    singer_discretize<Scalar>(dt, p_.accel_tau_s, p_.accel_sd_mps2, F, Q);
    Vec6s x;
    for (int i = 0; i < 2; ++i) {
      const Vec3<Scalar> xi(x_(i), x_(2 + i), x_(4 + i));
      const Vec3<Scalar> yi = F * xi;
      x(i) = yi(0);
      x(2 + i) = yi(1);
      x(4 + i) = yi(2);
    }
    return x;
  }
  void initialise(const PadInWorld<Scalar>& m, const Mat2<Scalar>& R) noexcept {
    x_.setZero();
    x_.template head<2>() = m.p_pad_world_m.template head<2>();
    P_.setZero();
    P_.template topLeftCorner<2, 2>() = R;
    P_(2, 2) = P_(3, 3) = p_.initial_velocity_sd_mps * p_.initial_velocity_sd_mps;
    P_(4, 4) = P_(5, 5) = p_.accel_sd_mps2 * p_.accel_sd_mps2;
    initialise_yaw(m.pad_yaw_rad);
    t_ = m.t_exposure;
    initialised_ = true;
    rejections_ = 0;
    alt_valid_ = false;
  }
  void initialise_yaw(Scalar yaw) noexcept {
    yaw_ = yaw;
    yaw_rate_ = Scalar(0);
    Py_ << p_.yaw_sd_rad * p_.yaw_sd_rad, Scalar(0), Scalar(0), Scalar(0.01);
    yaw_rejections_ = 0;
  }
  void predict(Scalar dt) noexcept {
    Mat3<Scalar> F3, Q3;
    singer_discretize<Scalar>(dt, p_.accel_tau_s, p_.accel_sd_mps2, F3, Q3);
    Mat6s F = Mat6s::Zero(), Q = Mat6s::Zero();
    for (int i = 0; i < 2; ++i) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
          F(2 * r + i, 2 * c + i) = F3(r, c);
          Q(2 * r + i, 2 * c + i) = Q3(r, c);
        }
      }
    }
    x_ = F * x_;
    P_ = F * P_ * F.transpose() + Q;
    symmetrize(P_);
    if (alt_valid_) {
      x_alt_ = F * x_alt_;
      P_alt_ = F * P_alt_ * F.transpose() + Q;
      symmetrize(P_alt_);
    }
    yaw_ = wrap_angle<Scalar>(yaw_ + dt * yaw_rate_);
    Mat2<Scalar> Fy;
    Fy << Scalar(1), dt, Scalar(0), Scalar(1);
    const Scalar qy = p_.yaw_accel_sd_radps2 * p_.yaw_accel_sd_radps2;
    const Scalar dt2 = dt * dt, dt3 = dt2 * dt, dt4 = dt3 * dt;
    Mat2<Scalar> Qy;
    Qy << qy * dt4 / Scalar(4), qy * dt3 / Scalar(2), qy * dt3 / Scalar(2), qy * dt2;
    Py_ = Fy * Py_ * Fy.transpose() + Qy;
  }

  Params p_;
  bool params_ok_ = true;
  Vec6s x_ = Vec6s::Zero();
  Mat6s P_ = Mat6s::Identity();
  Scalar yaw_ = Scalar(0), yaw_rate_ = Scalar(0);
  Mat2<Scalar> Py_ = Mat2<Scalar>::Identity();
  TimeS t_ = 0.0;
  bool initialised_ = false;
  int rejections_ = 0;
  int yaw_rejections_ = 0;
  // the state without the last fused position (Params::retract_window_s)
  Vec6s x_alt_ = Vec6s::Zero();
  Mat6s P_alt_ = Mat6s::Identity();
  Scalar suspect_score_ = Scalar(0);
  TimeS t_suspect_ = 0.0;
  bool alt_valid_ = false;
  std::uint32_t retractions_ = 0;
};

}  // namespace deckland
