// deckland/sim/world.hpp — one closed-loop landing: vessel, sea, wind, vehicle,
// sensors, autopilot and a landing controller, stepped together.
//
// Timing (simulated): physics, the PX4-like position controller and the
// vehicle-state stream to the host at 100 Hz; the landing controller's
// step() at 50 Hz; camera frames at 20 fps, delivered `latency` after their
// exposure through a delay line; ultrasonic at 30 Hz; vessel GNSS at 1 Hz;
// the land detector reporting contact `land_detector_delay_s` late.
//
// The controller sees only what a real host would: its own navigation
// estimate (GNSS/IMU-like errors), noisy tag corners, noisy and spiky ranges,
// the vessel's GNSS fix with metres of error. The world keeps the truth and
// decides the outcome at the first contact (sim/scenario.hpp).
//
// `Controller` is any type with the LandingController input API
// (push_vehicle_state, push_tags, push_range, push_vessel_fix,
// push_land_detector, step, state, retries, telemetry); `CameraSource` turns
// the true camera_T_platform into tag observations (GeometricCameraSource
// here; a rendered one lives with the renderer).
//
// No I/O; allocation only at construction (vessel replay log).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <type_traits>
#include <utility>

#include "deckland/core/frames.hpp"
#include "deckland/core/static_vector.hpp"
#include "deckland/core/types.hpp"
#include "deckland/estimation/vehicle_history.hpp"
#include "deckland/fsm/landing_fsm.hpp"
#include "deckland/landing_controller.hpp"
#include "deckland/sim/delay_line.hpp"
#include "deckland/sim/geometric_camera.hpp"
#include "deckland/sim/nav_error.hpp"
#include "deckland/sim/px4_position_controller.hpp"
#include "deckland/sim/quadrotor.hpp"
#include "deckland/sim/random.hpp"
#include "deckland/sim/sample_clock.hpp"
#include "deckland/sim/scenario.hpp"
#include "deckland/sim/ultrasonic.hpp"
#include "deckland/sim/vessel.hpp"
#include "deckland/sim/wind.hpp"
#include "deckland/vision/camera_model.hpp"
#include "deckland/vision/pad_layout.hpp"
#include "deckland/vision/tag_observation.hpp"

namespace deckland::sim {

using FrameObservations = StaticVector<TagObservation<double>, 32>;

/// The geometric camera as a frame source (true corners + noise, no rendering).
class GeometricCameraSource {
 public:
  explicit GeometricCameraSource(const GeometricCameraParams& p = {}) noexcept : cam_(p) {}
  [[nodiscard]] Status observe(double /*t_exposure*/, const Transform3<double>& camera_T_platform,
                               const PadLayout<double>& layout, const PinholeCamera<double>& camera, Rng& rng,
                               FrameObservations& out) noexcept {
    return cam_.observe(camera_T_platform, layout, camera, rng, out);
  }
  [[nodiscard]] const GeometricCameraParams& params() const noexcept { return cam_.params(); }

 private:
  GeometricCamera cam_;
};

/// One tick of the world, for logs and plots (truth and estimates).
struct TickRecord {
  double t_s = 0.0;
  LandingState state = LandingState::Rendezvous;
  Vec3<double> uav_ned = Vec3<double>::Zero();
  Vec3<double> uav_v_ned = Vec3<double>::Zero();
  Vec3<double> sp_ned = Vec3<double>::Zero();
  Vec3<double> sp_v_ff_ned = Vec3<double>::Zero();
  Vec3<double> pad_ned = Vec3<double>::Zero();   ///< true pad centre
  Vec3<double> pad_v_ned = Vec3<double>::Zero(); ///< true pad centre velocity
  Vec3<double> deck_rpy = Vec3<double>::Zero();  ///< vessel roll, pitch, yaw
  int tags_seen = 0;                             ///< in the last delivered frame
  double range_m = std::numeric_limits<double>::quiet_NaN();  ///< last ultrasonic reading (NaN = none)
  double rel_vz_est = std::numeric_limits<double>::quiet_NaN();
  double rel_vz_true = 0.0;
  double height_est = std::numeric_limits<double>::quiet_NaN();
  double height_true = 0.0;                      ///< gear above the pad surface (vertical)
  bool motors_off = false;
  double deck_vz_est = std::numeric_limits<double>::quiet_NaN();  ///< the controller's deck velocity (NED z)
  Vec3<double> sp_a_ff_ned = Vec3<double>::Constant(std::numeric_limits<double>::quiet_NaN());  ///< the controller's
  int compensation_phase = 0;                    ///< LandingTelemetry::compensation_phase (0 outside LandingController)
  bool blind_hold = false;                       ///< LandingTelemetry::blind_hold
  BackoffReason backoff_reason = BackoffReason::None;  ///< LandingTelemetry::backoff_reason
  bool deck_accel_predicted = false;             ///< LandingTelemetry::deck_accel_predicted
  bool dead_zone_floor = false;                  ///< LandingTelemetry::dead_zone_floor
  bool dead_zone_ceiling = false;                ///< LandingTelemetry::dead_zone_ceiling
  /// What the autopilot was sent this tick (the controller's setpoint, or the deck oracle's)
  Vec3<double> autopilot_v_ff_ned = Vec3<double>::Constant(std::numeric_limits<double>::quiet_NaN());
  Vec3<double> autopilot_a_ff_ned = Vec3<double>::Constant(std::numeric_limits<double>::quiet_NaN());
  bool deck_oracle_active = false;               ///< Scenario::deck_oracle replaced the vertical feed-forward
  bool pad_oracle_active = false;                ///< Scenario::pad_oracle replaced the horizontal acceleration
  /// The host's navigation estimate of the vehicle position (what the controller was told; uav_ned plus
  /// the simulated GNSS/EKF error) and the controller's pad centre in that frame (LandingTelemetry::pad_xy_m;
  /// NaN without a pad estimate or outside LandingController). Their difference against pad_ned - uav_ned
  /// is the error of the relative position the controller steers by; what is left of the touchdown
  /// offset is the autopilot's tracking.
  Vec3<double> nav_ned = Vec3<double>::Zero();
  Vec2<double> pad_est_xy = Vec2<double>::Constant(std::numeric_limits<double>::quiet_NaN());
};

struct WorldParams {
  QuadrotorParams quad{};
  Px4PositionControllerParams px4{};
  UltrasonicParams ultrasonic{};
  GeometricCameraParams camera{};
  VehicleNavErrorParams nav{};
  VesselGnssErrorParams vessel_gnss{};
  PinholeCamera<double> intrinsics{};
  /// Mounting (must match the controller's LandingParams): camera and
  /// ultrasonic 5 cm below the body origin, gear bottom 15 cm below.
  Transform3<double> body_T_camera =
      make_transform<double>(body_R_camera_down<double>(), Vec3<double>(0.0, 0.0, 0.05));
  Vec3<double> body_t_range_sensor = Vec3<double>(0.0, 0.0, 0.05);
  double gear_bottom_z_body_m = 0.15;
  double gear_half_length_m = 0.15;  ///< skids: +-0.15 m fore/aft ...
  double gear_half_width_m = 0.15;   ///< ... and 0.30 m apart
  double body_radius_m = 0.30;       ///< the frame and propellers, for the roll-bar
  double physics_dt_s = 0.01;
  double control_period_s = 0.02;
  double vessel_fix_period_s = 1.0;
  double accel_noise_sd_mps2 = 0.05;  ///< on the acceleration the host reports
};

/// What the host configures to match this simulated vehicle: its mounting,
/// camera, the sonar's echo model and, when the scenario says so, the deck's
/// calm height. Everything else of `base` (the method and its tuning) is kept.
template <typename Scalar>
[[nodiscard]] inline LandingParams<Scalar> host_params(const Scenario& sc, LandingParams<Scalar> base,
                                                     const WorldParams& wp = {}) noexcept {
  base.body_T_camera = wp.body_T_camera.template cast<Scalar>();
  base.body_t_range_sensor = wp.body_t_range_sensor.template cast<Scalar>();
  base.gear_bottom_z_body_m = Scalar(wp.gear_bottom_z_body_m);
  base.camera = wp.intrinsics.template cast<Scalar>();
  base.heave.range_tilt_model = RangeTiltModel::NearestEcho;  // sim::UltrasonicSensor: first echo = perpendicular
  base.heave.range_dead_zone_m = Scalar(wp.ultrasonic.dead_zone_m);
  base.heave.range_max_m = Scalar(wp.ultrasonic.max_range_m);
  if (sc.host_knows_deck_height) base.deck_z_hint_m = Scalar(-VesselGeometry{}.deck_height_m);
  return base;
}

template <typename Controller, typename CameraSource = GeometricCameraSource>
class World {
 public:
  World(const Scenario& sc, Controller& controller, const WorldParams& wp = {},
        const PadLayout<double>& layout = reference_pad<double>(), CameraSource camera = CameraSource())
      : sc_(sc),
        wp_(wp),
        layout_(layout),
        ctrl_(controller),
        camera_(std::move(camera)),
        rng_(sc.seed),
        rng_camera_(rng_.split(1)),
        rng_range_(rng_.split(2)),
        rng_faults_(rng_.split(3)),
        vessel_(make_vessel(sc, rng_.split(4))),
        quad_(wp.quad),
        px4_(wp.px4),
        ultrasonic_(wp.ultrasonic),
        wind_(make_wind(sc), rng_.split(5)),
        nav_(wp.nav, rng_.split(6)),
        gnss_(wp.vessel_gnss, rng_.split(7)),
        range_clock_(wp.ultrasonic.rate_hz),
        camera_clock_(wp.camera.fps) {
    // GNSS bias: the rendezvous point is start_offset_m from the vessel, in a seeded direction
    const double a = rng_.uniform(-kPi<double>, kPi<double>);
    gnss_bias_ = Vec3<double>(sc.start_offset_m * std::cos(a), sc.start_offset_m * std::sin(a), 0.0);
    // the vehicle starts start_distance_m from the vessel, hovering
    const VesselState v0 = vessel_.state(0.0);
    const double b = rng_.uniform(-kPi<double>, kPi<double>);
    QuadrotorState q0;
    q0.position_ned = v0.world_T_vessel.translation() +
                      Vec3<double>(sc.start_distance_m * std::cos(b), sc.start_distance_m * std::sin(b), 0.0);
    q0.position_ned.z() = -sc.start_height_m;
    q0.world_R_body = rotation_z<double>(rng_.uniform(-kPi<double>, kPi<double>));
    q0.thrust_n = wp.quad.hover_thrust_n();
    static_cast<void>(quad_.set_state(q0));
    schedule_faults();
  }

  /// Advances one physics tick. False once the flight is over.
  bool step() noexcept {
    if (done_) return false;
    t_ += wp_.physics_dt_s;
    const VesselState vs = vessel_.state(t_);
    vessel_state_ = vs;
    // the pad's true acceleration, for the oracles only; NaN on the first tick
    Vec3<double> a_true = Vec3<double>::Constant(std::numeric_limits<double>::quiet_NaN());
    if (sc_.deck_oracle != DeckOracle::Off || sc_.pad_oracle) {
      a_true = (vs.v_pad_world_mps - oracle_prev_v_mps_) / wp_.physics_dt_s;
      oracle_prev_v_mps_ = vs.v_pad_world_mps;
    }
    const Vec3<double> wind = wind_.step(wp_.physics_dt_s);
    if (!attached_) {
      static_cast<void>(quad_.step(wp_.physics_dt_s, cmd_, wind));
      check_contact(vs);
    }
    if (attached_) follow_deck(vs);
    const QuadrotorState qs = quad_.state();
    // the host's navigation estimate
    const NavEstimate est = nav_.apply(wp_.physics_dt_s, qs.position_ned, qs.velocity_ned, qs.world_R_body);
    VehicleState<double> host;
    host.t = t_;
    host.p_world_m = est.position_ned_m;
    nav_p_ = est.position_ned_m;
    host.v_world_mps = est.velocity_ned_mps;
    host.world_q_body = Quat<double>(est.world_R_body);
    const double n0 = rng_.normal(0.0, wp_.accel_noise_sd_mps2);
    const double n1 = rng_.normal(0.0, wp_.accel_noise_sd_mps2);
    const double n2 = rng_.normal(0.0, wp_.accel_noise_sd_mps2);
    host.a_world_mps2 = quad_.acceleration_ned() + Vec3<double>(n0, n1, n2);
    static_cast<void>(ctrl_.push_vehicle_state(host));
    sense(vs, qs);
    // the landing controller at its own rate
    if (t_ + 1e-9 >= t_next_control_) {
      t_next_control_ += wp_.control_period_s;
      sp_ = ctrl_.step(t_);
      observe_state(vs);
    }
    // the autopilot's position controller
    PositionSetpoint psp;
    oracle_active_ = false;
    pad_oracle_active_ = false;
    if (sp_.valid) {
      psp.position_ned = sp_.position_ned;
      psp.velocity_ff_ned = sp_.velocity_ff_ned;
      psp.acceleration_ff_ned = sp_.acceleration_ff_ned;
      psp.yaw_rad = sp_.yaw_rad;
      psp.motors_off = sp_.motors_off;
      oracle_active_ = apply_deck_oracle(vs, qs, a_true.z(), psp);
      pad_oracle_active_ = apply_pad_oracle(a_true, psp);
    } else {
      psp.position_ned = qs.position_ned;  // no setpoint yet: the autopilot holds
    }
    psp_ = psp;
    PositionControllerState pcs;
    pcs.position_ned = est.position_ned_m;
    pcs.velocity_ned = est.velocity_ned_mps;
    pcs.world_R_body = est.world_R_body;
    cmd_ = px4_.update(wp_.physics_dt_s, pcs, psp).command;
    record(vs, qs);
    finish_if_over();
    return !done_;
  }

  /// Runs to the end; returns the result.
  const FlightResult& run() noexcept {
    while (step()) {
    }
    return result_;
  }

  [[nodiscard]] const FlightResult& result() const noexcept { return result_; }
  [[nodiscard]] bool done() const noexcept { return done_; }
  [[nodiscard]] double time_s() const noexcept { return t_; }
  [[nodiscard]] const TickRecord& last_record() const noexcept { return rec_; }
  /// True on the ticks where the landing controller stepped (log one row per control tick).
  [[nodiscard]] bool control_tick() const noexcept { return control_tick_last_; }
  [[nodiscard]] const VesselMotion& vessel() const noexcept { return vessel_; }
  [[nodiscard]] const VesselState& vessel_state() const noexcept { return vessel_state_; }
  [[nodiscard]] const Quadrotor& quad() const noexcept { return quad_; }
  /// The wind, with the faults' discrete gusts scheduled (at construction).
  [[nodiscard]] const WindModel& wind() const noexcept { return wind_; }
  [[nodiscard]] const Scenario& scenario() const noexcept { return sc_; }
  [[nodiscard]] const CameraSource& camera_source() const noexcept { return camera_; }

 private:
  struct Frame {
    double t_exposure = 0.0;
    FrameObservations obs;
  };

  static VesselMotion make_vessel(const Scenario& sc, Rng rng) {
    VesselParams vp;
    vp.waves.hs_m = sc.hs_m;
    vp.waves.direction_rad = sc.wave_direction_rad;
    vp.heading_rad = sc.vessel_heading_rad;
    vp.drift_speed_mps = sc.drift_mps;
    vp.drift_direction_rad = sc.drift_direction_rad;
    vp.transit_speed_mps = sc.transit_mps;
    if (!sc.replay.empty()) {
      ReplayParams rp;
      rp.log_has_heave = sc.replay_has_heave;
      return VesselMotion(vp, sc.replay, rp, rng);
    }
    return VesselMotion(vp, rng);
  }
  static WindParams make_wind(const Scenario& sc) noexcept {
    WindParams w;
    w.mean_speed_mps = std::max(0.0, sc.wind_mps);
    w.direction_rad = sc.wind_direction_rad;
    w.gust_sd_mps = std::max(0.0, sc.gust_mps);
    return w;
  }

  void schedule_faults() noexcept {
    const Faults& f = sc_.faults;
    if (f.strong_gusts) {
      // three gusts while the landing happens: the first 5-40 s in, each next 10-40 s after the one
      // before ends (the same four draws per gust as before, so the other faults' schedules stay)
      double prev_end = 0.0;
      for (int i = 0; i < 3; ++i) {
        const double start = prev_end + (i == 0 ? rng_faults_.uniform(5.0, 40.0) : rng_faults_.uniform(10.0, 40.0));
        const double dir = rng_faults_.uniform(-kPi<double>, kPi<double>);
        const double peak = rng_faults_.uniform(4.0, 10.0);
        const double dur = rng_faults_.uniform(2.0, 6.0);
        static_cast<void>(
            wind_.inject_gust(start, dur, Vec3<double>(peak * std::cos(dir), peak * std::sin(dir), 0.0), 0.5 * dur * 0.5));
        prev_end = start + dur;
      }
    }
    if (f.gnss_jump) {
      const double tj = rng_faults_.uniform(5.0, 60.0);
      const double dir = rng_faults_.uniform(-kPi<double>, kPi<double>);
      static_cast<void>(gnss_.inject_jump(tj, Vec3<double>(5.0 * std::cos(dir), 5.0 * std::sin(dir), 0.0)));
    }
    if (f.vision_dropouts) {
      double t = rng_faults_.uniform(10.0, 40.0);
      for (auto& w : dropout_windows_) {
        const double len = rng_faults_.uniform(0.5, 3.0);
        w = {t, t + len};
        t += len + rng_faults_.uniform(10.0, 40.0);
      }
    }
    if (f.range_spike_bursts || f.range_dropout_bursts) {
      double t = rng_faults_.uniform(10.0, 30.0);
      for (auto& w : range_bursts_) {
        const double len = rng_faults_.uniform(0.3, 1.5);
        w = {t, t + len};
        t += len + rng_faults_.uniform(5.0, 25.0);
      }
    }
  }
  // Scenario::deck_oracle: the true deck velocity and acceleration into the vertical feed-forward.
  // (the true deck acceleration: the pad's true vertical velocity differenced over the physics tick;
  // a replayed vessel's velocity is constant between its log samples, so replay takes no oracle)
  // True when it replaced them.
  bool apply_deck_oracle([[maybe_unused]] const VesselState& vs, [[maybe_unused]] const QuadrotorState& qs,
                         [[maybe_unused]] double az_true_mps2, [[maybe_unused]] PositionSetpoint& psp) noexcept {
    if constexpr (std::is_same_v<Controller, LandingController<double>>) {
      if (sc_.deck_oracle == DeckOracle::Off || !sc_.replay.empty() || ctrl_.state() != LandingState::Compensation)
        return false;
      const LandingTelemetry<double>& tel = ctrl_.telemetry();
      if (tel.compensation_phase == 3 || tel.blind_hold || !std::isfinite(tel.deck_vz_mps) ||
          !std::isfinite(psp.velocity_ff_ned.z()) || !std::isfinite(az_true_mps2))
        return false;
      if (sc_.deck_oracle == DeckOracle::VerticalMeasured && !ultrasonic_could_measure(vs, qs)) return false;
      psp.velocity_ff_ned.z() += vs.v_pad_world_mps.z() - tel.deck_vz_mps;
      psp.acceleration_ff_ned.z() = az_true_mps2;
      return true;
    }
    return false;
  }

  // Scenario::pad_oracle: the pad's true horizontal acceleration, times (1 + the simulated autopilot's
  // velocity-loop D gain), into the horizontal acceleration fed forward. True when it replaced it.
  bool apply_pad_oracle([[maybe_unused]] const Vec3<double>& a_true, [[maybe_unused]] PositionSetpoint& psp) noexcept {
    if constexpr (std::is_same_v<Controller, LandingController<double>>) {
      if (!sc_.pad_oracle || !sc_.replay.empty() || ctrl_.state() != LandingState::Compensation) return false;
      if (!std::isfinite(psp.acceleration_ff_ned.x()) || !std::isfinite(psp.acceleration_ff_ned.y()) ||
          !std::isfinite(a_true.x()) || !std::isfinite(a_true.y()))
        return false;
      const double scale = 1.0 + wp_.px4.xy_vel_d_acc;  // what that autopilot needs to follow it exactly
      psp.acceleration_ff_ned.x() = scale * a_true.x();
      psp.acceleration_ff_ned.y() = scale * a_true.y();
      return true;
    }
    return false;
  }

  // The ultrasonic's ray from the vehicle state (no random draws).
  struct RangeRay {
    RayHit hit;
    double incidence_rad = 0.0;
  };
  RangeRay range_ray(const VesselState& vs, const QuadrotorState& qs) const noexcept {
    const Vec3<double> origin = qs.position_ned + qs.world_R_body * wp_.body_t_range_sensor;
    const Vec3<double> dir = qs.world_R_body.col(2);
    RangeRay out;
    out.hit = vessel_.intersect_ray(vs, origin, dir, wp_.ultrasonic.max_range_m + 1.0);
    if (out.hit.surface != RaySurface::None)
      out.incidence_rad = std::acos(std::clamp(std::abs(dir.dot(out.hit.normal_world)), 0.0, 1.0));
    return out;
  }
  // Geometry alone (no dropout, spike or fault): the sensor's nearest point inside its beam is beyond
  // its dead zone and within its range, at an incidence inside its cone (UltrasonicSensor::measure).
  bool ultrasonic_could_measure(const VesselState& vs, const QuadrotorState& qs) const noexcept {
    const RangeRay ray = range_ray(vs, qs);
    if (ray.hit.surface == RaySurface::None || !(ray.incidence_rad < wp_.ultrasonic.cone_half_angle_rad)) return false;
    const double r = ray.hit.range_m * std::cos(ray.incidence_rad);
    return r > wp_.ultrasonic.dead_zone_m && r <= wp_.ultrasonic.max_range_m;
  }

  static bool in_windows(const std::array<std::array<double, 2>, 8>& ws, double t) noexcept {
    for (const auto& w : ws) {
      if (t >= w[0] && t < w[1]) return true;
    }
    return false;
  }

  // Sensors: ultrasonic, camera (with latency), vessel GNSS, land detector.
  void sense(const VesselState& vs, const QuadrotorState& qs) noexcept {
    // ultrasonic at 30 Hz
    if (range_clock_.due(t_)) {
      const RangeRay ray = range_ray(vs, qs);
      UltrasonicReading r;
      r.valid = false;
      if (ray.hit.surface != RaySurface::None) {
        r = ultrasonic_.measure(ray.hit.range_m, ray.incidence_rad, rng_range_);
      } else {
        static_cast<void>(rng_range_.uniform());  // keep the stream aligned with or without a hit
      }
      const bool burst = in_windows(range_bursts_, t_);
      if (burst && sc_.faults.range_dropout_bursts && (!sc_.faults.range_spike_bursts || rng_faults_.bernoulli(0.5))) {
        r.valid = false;
      } else if (burst && sc_.faults.range_spike_bursts && rng_faults_.bernoulli(0.5)) {
        r.valid = true;
        r.range_m = rng_faults_.uniform(wp_.ultrasonic.dead_zone_m, wp_.ultrasonic.max_range_m);
      }
      if (r.valid) {
        last_range_ = r.range_m;
        static_cast<void>(ctrl_.push_range(t_, r.range_m));
      } else {
        last_range_ = std::numeric_limits<double>::quiet_NaN();
      }
    }
    // camera at 20 fps, released after the latency
    if (camera_clock_.due(t_)) {
      Frame f;
      f.t_exposure = t_;
      const Transform3<double> world_T_body = make_transform<double>(qs.world_R_body, qs.position_ned);
      const Transform3<double> camera_T_platform = inverse<double>(world_T_body * wp_.body_T_camera) * vs.world_T_platform;
      static_cast<void>(camera_.observe(t_, camera_T_platform, layout_, wp_.intrinsics, rng_camera_, f.obs));
      apply_vision_faults(f);
      double latency = sc_.latency_s;
      if (sc_.faults.random_latency) latency = rng_faults_.uniform(0.0, 0.2);
      // a camera pipeline delivers in order: a frame never overtakes the previous one
      const double release = std::max(t_ + latency, last_release_);
      last_release_ = release;
      static_cast<void>(frames_.push(release, f));
    }
    Frame f;
    while (frames_.pop_ready(t_, f)) {
      tags_last_frame_ = static_cast<int>(f.obs.size());
      static_cast<void>(ctrl_.push_tags(f.t_exposure, Span<TagObservation<double>>(f.obs.data(), f.obs.size())));
    }
    // vessel GNSS at 1 Hz (the antenna sits at the vessel origin, for simplicity)
    if (t_ + 1e-9 >= t_next_fix_) {
      t_next_fix_ += wp_.vessel_fix_period_s;
      const VesselGnssFix fix = gnss_.apply(t_, vs.world_T_vessel.translation(), vs.yaw_rad);
      static_cast<void>(ctrl_.push_vessel_fix(t_, fix.position_ned_m + gnss_bias_));
    }
    // land detector: contact reported late
    const bool contact_reported = attached_ && t_ - result_.touchdown.t_s >= sc_.land_detector_delay_s;
    static_cast<void>(ctrl_.push_land_detector(t_, contact_reported));
  }

  void apply_vision_faults(Frame& f) noexcept {
    const Faults& fl = sc_.faults;
    if (fl.vision_dropouts && in_windows(dropout_windows_, t_)) {
      f.obs.clear();
      return;
    }
    if (fl.false_detections && !f.obs.empty() && rng_faults_.bernoulli(0.03)) {
      // a valid id whose corners are displaced: a reflection, another pad, a misdecode
      auto& o = f.obs[static_cast<std::size_t>(rng_faults_.below(f.obs.size()))];
      const double du = rng_faults_.uniform(-150.0, 150.0);
      const double dv = rng_faults_.uniform(-150.0, 150.0);
      for (auto& c : o.corners_px) c += Vec2<double>(du, dv);
    }
    if (fl.pose_flips && !f.obs.empty() && rng_faults_.bernoulli(0.03)) {
      auto& o = f.obs[static_cast<std::size_t>(rng_faults_.below(f.obs.size()))];
      const Vec2<double> c0 = o.corners_px[0];
      for (std::size_t i = 0; i < 3; ++i) o.corners_px[i] = o.corners_px[i + 1];
      o.corners_px[3] = c0;  // rotated corner order: the tag's pose turns by 90 deg
    }
  }

  // Gear points and the roll-bar against the deck, the pad and the water.
  void check_contact(const VesselState& vs) noexcept {
    const QuadrotorState qs = quad_.state();
    const Mat3<double> R = qs.world_R_body;
    // roll-bar: the vehicle's body is a sphere of body_radius_m around its origin
    const Vec3<double> body_vessel = inverse<double>(vs.world_T_vessel) * qs.position_ned;
    if (vessel_.geometry().rollbar_distance_m(body_vessel) < wp_.body_radius_m) {
      touch(vs, qs, body_vessel, false);
      result_.touchdown.rollbar = true;
      return;
    }
    const double sx[4] = {1, 1, -1, -1}, sy[4] = {1, -1, 1, -1};
    for (int i = 0; i < 4; ++i) {
      const Vec3<double> p_body(sx[i] * wp_.gear_half_length_m, sy[i] * wp_.gear_half_width_m, wp_.gear_bottom_z_body_m);
      const Vec3<double> p = qs.position_ned + R * p_body;
      const DeckBelow d = vessel_.deck_below(vs, p);
      if (d.on_deck && d.height_above_m <= 0.0 && d.height_above_m > -0.5) {
        const Vec3<double> gear_world = qs.position_ned + R * Vec3<double>(0, 0, wp_.gear_bottom_z_body_m);
        touch(vs, qs, inverse<double>(vs.world_T_vessel) * gear_world, true);
        return;
      }
      if (!d.on_deck && p.z() >= -vessel_.waves().max_elevation_bound_m()) {  // cheap test first
        const double water_down = -vessel_.waves().elevation_m(p.x(), p.y(), t_);
        if (p.z() >= water_down) {
          const Vec3<double> gear_world = qs.position_ned + R * Vec3<double>(0, 0, wp_.gear_bottom_z_body_m);
          touch(vs, qs, inverse<double>(vs.world_T_vessel) * gear_world, false);
          result_.touchdown.water = true;
          return;
        }
      }
    }
  }

  void touch(const VesselState& vs, const QuadrotorState& qs, const Vec3<double>& gear_vessel, bool deck) noexcept {
    Touchdown& td = result_.touchdown;
    td.happened = true;
    td.t_s = t_;
    td.gear_vessel_m = gear_vessel;
    td.gear_platform_m = vessel_.geometry().platform_from_vessel(gear_vessel);
    td.offset_m = td.gear_platform_m.template head<2>().norm();
    td.on_deck = deck;
    td.on_pad = deck && vessel_.geometry().on_pad(td.gear_platform_m);
    const Vec3<double> v_point = VesselMotion::point_velocity_world(vs, gear_vessel);
    const Vec3<double> normal_down = vs.world_T_vessel.linear().col(2);  // vessel z (into the deck)
    td.rel_vz_mps = (qs.velocity_ned - v_point).dot(normal_down);
    td.tilt_deg = std::acos(std::clamp(normal_down.z(), -1.0, 1.0)) * 180.0 / kPi<double>;
    attached_ = deck;
    contact_vessel_ = gear_vessel;
    contact_yaw_offset_ = yaw_from_rotation<double>(qs.world_R_body) - vs.yaw_rad;
    if (!deck) done_after_ = t_;  // the water or the roll-bar: over at once
  }

  // Once down, the vehicle moves with the deck (its gear resting where it touched).
  void follow_deck(const VesselState& vs) noexcept {
    QuadrotorState q = quad_.state();
    const Mat3<double> R = vs.world_T_vessel.linear() * rotation_z<double>(contact_yaw_offset_);
    const Vec3<double> gear_world = vs.world_T_vessel * contact_vessel_;
    q.world_R_body = R;
    q.position_ned = gear_world - R * Vec3<double>(0, 0, wp_.gear_bottom_z_body_m);
    q.velocity_ned = VesselMotion::point_velocity_world(vs, contact_vessel_);
    q.thrust_n = std::min(q.thrust_n, wp_.quad.hover_thrust_n());
    static_cast<void>(quad_.set_state(q));
  }

  void observe_state(const VesselState& /*vs*/) noexcept {
    control_tick_ = true;
    const LandingState s = ctrl_.state();
    if (s == LandingState::Aborted) {
      if (std::isnan(t_aborted_)) t_aborted_ = t_;
      const double h = -quad_.position_ned().z();  // above the mean sea level
      result_.min_abort_height_m = std::isnan(result_.min_abort_height_m) ? h : std::min(result_.min_abort_height_m, h);
    }
  }

  void record(const VesselState& vs, const QuadrotorState& qs) noexcept {
    rec_.t_s = t_;
    rec_.state = ctrl_.state();
    rec_.uav_ned = qs.position_ned;
    rec_.uav_v_ned = qs.velocity_ned;
    rec_.sp_ned = sp_.position_ned;
    rec_.sp_v_ff_ned = sp_.velocity_ff_ned;
    rec_.pad_ned = vs.world_T_platform.translation();
    rec_.pad_v_ned = vs.v_pad_world_mps;
    rec_.deck_rpy = Vec3<double>(vs.roll_rad, vs.pitch_rad, vs.yaw_rad);
    rec_.tags_seen = tags_last_frame_;
    rec_.range_m = last_range_;
    rec_.rel_vz_est = ctrl_.telemetry().rel_vz_mps;
    rec_.rel_vz_true = qs.velocity_ned.z() - vs.v_pad_world_mps.z();
    rec_.height_est = ctrl_.telemetry().height_m;
    const Vec3<double> gear = qs.position_ned + qs.world_R_body * Vec3<double>(0, 0, wp_.gear_bottom_z_body_m);
    const DeckBelow d = vessel_.deck_below(vs, gear);
    rec_.height_true = d.on_deck ? d.height_above_m : vs.world_T_platform.translation().z() - gear.z();
    rec_.motors_off = sp_.motors_off;
    rec_.sp_a_ff_ned = sp_.acceleration_ff_ned;
    if constexpr (std::is_same_v<Controller, LandingController<double>>) {
      rec_.deck_vz_est = ctrl_.telemetry().deck_vz_mps;
      rec_.compensation_phase = ctrl_.telemetry().compensation_phase;
      rec_.blind_hold = ctrl_.telemetry().blind_hold;
      rec_.backoff_reason = ctrl_.telemetry().backoff_reason;
      rec_.deck_accel_predicted = ctrl_.telemetry().deck_accel_predicted;
      rec_.dead_zone_floor = ctrl_.telemetry().dead_zone_floor;
      rec_.dead_zone_ceiling = ctrl_.telemetry().dead_zone_ceiling;
      rec_.pad_est_xy = ctrl_.telemetry().pad_xy_m;
    }
    rec_.autopilot_v_ff_ned = psp_.velocity_ff_ned;
    rec_.autopilot_a_ff_ned = psp_.acceleration_ff_ned;
    rec_.deck_oracle_active = oracle_active_;
    rec_.pad_oracle_active = pad_oracle_active_;
    rec_.nav_ned = nav_p_;
    control_tick_last_ = control_tick_;
    control_tick_ = false;
  }

  void finish_if_over() noexcept {
    result_.sim_time_s = t_;
    result_.retries = ctrl_.retries();
    const Touchdown& td = result_.touchdown;
    if (td.happened && std::isnan(done_after_)) done_after_ = t_ + 2.0;  // let the controller confirm
    const bool aborted_long = !std::isnan(t_aborted_) && t_ - t_aborted_ > 5.0;
    if (!(t_ >= sc_.duration_s || aborted_long || (!std::isnan(done_after_) && t_ >= done_after_))) return;
    done_ = true;
    if (td.happened) {
      if (td.rollbar) {
        result_.outcome = Outcome::HitRollbar;
      } else if (!td.on_pad) {
        result_.outcome = Outcome::MissedPad;
      } else {
        result_.outcome = td.rel_vz_mps <= 1.0 ? Outcome::Landed : Outcome::HardLanding;
        result_.time_to_land_s = td.t_s;
      }
    } else {
      result_.outcome = ctrl_.state() == LandingState::Aborted ? Outcome::Aborted : Outcome::Timeout;
    }
  }

  Scenario sc_;
  WorldParams wp_;
  PadLayout<double> layout_;
  Controller& ctrl_;
  CameraSource camera_;
  Rng rng_, rng_camera_, rng_range_, rng_faults_;
  VesselMotion vessel_;
  VesselState vessel_state_{};
  Quadrotor quad_;
  Px4PositionController px4_;
  UltrasonicSensor ultrasonic_;
  WindModel wind_;
  VehicleNavError nav_;
  VesselGnssError gnss_;
  SampleClock range_clock_, camera_clock_;
  DelayLine<Frame, 16> frames_;
  AttitudeThrustCommand cmd_{};
  Setpoint<double> sp_{};
  FlightResult result_{};
  TickRecord rec_{};
  Vec3<double> gnss_bias_ = Vec3<double>::Zero();
  Vec3<double> contact_vessel_ = Vec3<double>::Zero();
  std::array<std::array<double, 2>, 8> dropout_windows_{};
  std::array<std::array<double, 2>, 8> range_bursts_{};
  double contact_yaw_offset_ = 0.0;
  double t_ = 0.0, t_next_control_ = 0.0, t_next_fix_ = 0.0, last_release_ = 0.0;
  double last_range_ = std::numeric_limits<double>::quiet_NaN();
  Vec3<double> nav_p_ = Vec3<double>::Zero();  ///< the host's latest position estimate (TickRecord::nav_ned)
  /// true pad NED velocity one physics tick ago (the oracles only)
  Vec3<double> oracle_prev_v_mps_ = Vec3<double>::Constant(std::numeric_limits<double>::quiet_NaN());
  bool oracle_active_ = false;
  bool pad_oracle_active_ = false;
  PositionSetpoint psp_{};  ///< what the autopilot was sent last
  double done_after_ = std::numeric_limits<double>::quiet_NaN();
  double t_aborted_ = std::numeric_limits<double>::quiet_NaN();
  int tags_last_frame_ = 0;
  bool attached_ = false, done_ = false, control_tick_ = false, control_tick_last_ = false;
};

}  // namespace deckland::sim
