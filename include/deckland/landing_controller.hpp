// deckland/landing_controller.hpp — the one class a host embeds.
//
// The host pushes timestamped inputs — its vehicle state estimate, the tags
// of every camera frame (or a fused pad pose), ultrasonic readings, the
// vessel's GNSS fix, its land detector — in any interleaving, and calls
// step(t) at its control rate (e.g. 50 Hz). step() returns a Setpoint (NED
// position, yaw, optional velocity feed-forward, a motors-off flag) and the
// state of the landing machine (fsm/landing_fsm.hpp). Everything is
// noexcept, allocation-free and deterministic; every input answers with a
// Status and bad input never reaches the setpoint, which is always finite.
//
// Inside: multi-tag fusion (vision/pose_fusion.hpp) -> the pad in the world
// at each image's exposure time (vision/pad_in_world.hpp, with the vehicle
// state history for latency) -> the pad's track (estimation/pad_tracker.hpp);
// ultrasonic and vision heights -> the heave filter
// (estimation/heave_filter.hpp) -> the deck's predicted heave
// (estimation/deck_predictor.hpp); the paper's laws (control/) per state.
//
// Frames: NED world, FRD body, optical camera. Times in s from the host's
// monotonic clock; every input stamp must come from that clock.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "deckland/control/altitude_steps.hpp"
#include "deckland/control/circle_search.hpp"
#include "deckland/control/heave_compensation.hpp"
#include "deckland/control/pi_tracker.hpp"
#include "deckland/control/placement.hpp"
#include "deckland/control/slanted_descent.hpp"
#include "deckland/core/covariance.hpp"
#include "deckland/core/frames.hpp"
#include "deckland/core/magnitude.hpp"
#include "deckland/core/ring_buffer.hpp"
#include "deckland/core/span.hpp"
#include "deckland/core/status.hpp"
#include "deckland/core/time.hpp"
#include "deckland/core/types.hpp"
#include "deckland/estimation/deck_accel_predictor.hpp"
#include "deckland/estimation/deck_predictor.hpp"
#include "deckland/estimation/heave_filter.hpp"
#include "deckland/estimation/pad_tracker.hpp"
#include "deckland/estimation/vehicle_history.hpp"
#include "deckland/fsm/landing_fsm.hpp"
#include "deckland/landing_params.hpp"
#include "deckland/vision/pad_in_world.hpp"
#include "deckland/vision/pad_layout.hpp"
#include "deckland/vision/pose_fusion.hpp"
#include "deckland/vision/tag_observation.hpp"

namespace deckland {

/// What the host sends its autopilot.
template <typename Scalar_ = double>
struct Setpoint {
  using Scalar = Scalar_;
  /// False until the first vehicle state: do not fly this setpoint.
  bool valid = false;
  Vec3<Scalar> position_ned = Vec3<Scalar>::Zero();  ///< m, always finite
  /// m/s feed-forward to add in the velocity loop; NaN components = none.
  Vec3<Scalar> velocity_ff_ned = Vec3<Scalar>::Constant(std::numeric_limits<Scalar>::quiet_NaN());
  /// m/s^2 feed-forward to add to the velocity loop's output (PX4
  /// trajectory_setpoint.acceleration); NaN components = none.
  Vec3<Scalar> acceleration_ff_ned = Vec3<Scalar>::Constant(std::numeric_limits<Scalar>::quiet_NaN());
  Scalar yaw_rad = Scalar(0);   ///< NED heading, always finite
  bool motors_off = false;      ///< cut the motors (only in Landing and Landed)
  LandingState state = LandingState::Rendezvous;
  Status status = Status::NotInitialized;  ///< Ok, or why the step could not use its inputs
};

/// Why Compensation is backing off (LandingTelemetry::backoff_reason): the rule that started the
/// back-off it is in (compensation phase 3), held until it approaches again; None in any other phase
/// and outside Compensation. Two rules at once: the first listed here, but VisionStale first of all.
enum class BackoffReason : std::uint8_t {
  None = 0,        ///< not backing off
  OffPad,          ///< off the pad low over the deck (Params::off_pad_radius_m, off_pad_vision_age_s)
  OffCentre,       ///< horizontal error beyond fsm.compensation_lost_radius_m
  PadCoasting,     ///< approach or hold: no frame for min(Params::max_pad_extrapolation_s, fsm.vision_stale_s)
  HeaveUnhealthy,  ///< approach or hold: the heave filter unhealthy for Params::heave_backoff_after_s
  VisionStale,     ///< final descent: no frame for fsm.vision_stale_s
  RangeLost,       ///< final descent: for Params::final_descent_range_timeout_s no range reading fused
                   ///< and none in the dead zone
};

[[nodiscard]] constexpr const char* to_string(BackoffReason r) noexcept {
  switch (r) {
    case BackoffReason::None: return "none";
    case BackoffReason::OffPad: return "off_pad";
    case BackoffReason::OffCentre: return "off_centre";
    case BackoffReason::PadCoasting: return "pad_coasting";
    case BackoffReason::HeaveUnhealthy: return "heave_unhealthy";
    case BackoffReason::VisionStale: return "vision_stale";
    case BackoffReason::RangeLost: return "range_lost";
  }
  return "unknown";
}

/// Estimates a host may log or display (NaN = unknown).
template <typename Scalar_ = double>
struct LandingTelemetry {
  using Scalar = Scalar_;
  Scalar height_m = std::numeric_limits<Scalar>::quiet_NaN();          ///< gear above the pad
  Scalar rel_vz_mps = std::numeric_limits<Scalar>::quiet_NaN();        ///< v_vehicle_z - v_deck_z (NED)
  Scalar deck_z_m = std::numeric_limits<Scalar>::quiet_NaN();          ///< NED down of the pad surface
  Scalar deck_vz_mps = std::numeric_limits<Scalar>::quiet_NaN();       ///< Eq. 6
  Vec2<Scalar> pad_xy_m = Vec2<Scalar>::Constant(std::numeric_limits<Scalar>::quiet_NaN());
  Vec2<Scalar> pad_v_xy_mps = Vec2<Scalar>::Constant(std::numeric_limits<Scalar>::quiet_NaN());
  Scalar pad_yaw_rad = std::numeric_limits<Scalar>::quiet_NaN();
  Scalar horizontal_error_m = std::numeric_limits<Scalar>::quiet_NaN();
  int tags_used = 0;
  Vec3<Scalar> last_pad_measurement_m = Vec3<Scalar>::Constant(std::numeric_limits<Scalar>::quiet_NaN());  ///< NED, at exposure
  TimeS last_pad_measurement_t = std::numeric_limits<double>::quiet_NaN();  ///< its exposure time
  bool heave_healthy = false;
  bool predictor_healthy = false;
  bool sway_predictor_healthy = false;  ///< both horizontal pad predictors (Params::sway_prediction)
  bool sway_coasting = false;           ///< the pad position is (partly) the sway prediction this tick
  bool feedforward_track = false;  ///< the acceleration fed forward is the feed-forward track's (Params::feedforward_accel_sd_mps2)
  bool deck_accel_predicted = false;  ///< the vertical acceleration fed forward this tick is the deck acceleration predictor's (Params::deck_accel_prediction)
  /// 0 approach, 1 hold (timing the touchdown), 2 final descent, 3 back off: the phase the previous
  /// step's setpoint left (this step's setpoint may have moved on); 0 when that setpoint was not
  /// Compensation's
  int compensation_phase = 0;
  BackoffReason backoff_reason = BackoffReason::None;  ///< in phase 3 (as compensation_phase): the rule that started it
  bool blind_hold = false;     ///< the approach or hold paused (and climbing, Params::blind_climb_mps), no height measured (Params::blind_hold_after_s)
  bool off_pad_climb = false;  ///< off the pad below off_pad_clearance_m: the setpoint climbs to it (Params::off_pad_clearance_m)
  bool contact_reported = false;  ///< the land detector's (fresh) contact flag, as reported
  bool contact_counted = false;   ///< ... and consistent with the height estimates: what the state machine sees
  bool dead_zone_floor = false;   ///< the deck predictor's fill was moved down to the gear this tick (Params::dead_zone_floor_age_s)
  bool dead_zone_ceiling = false; ///< ... or up to the range sensor's dead zone, from farther below (the same parameter)
};

template <typename Scalar_ = double, std::size_t MaxTags_ = 32>
class LandingController {
 public:
  using Scalar = Scalar_;
  static constexpr std::size_t MaxTags = MaxTags_;
  static constexpr std::size_t kEventCapacity = 64;
  using Params = LandingParams<Scalar>;
  using Layout = PadLayout<Scalar, MaxTags>;
  using Observation = TagObservation<Scalar>;
  using Fusion = PoseFusion<Scalar, MaxTags>;
  using FusionResultT = FusionResult<Scalar, MaxTags>;
  using State = VehicleState<Scalar>;
  using Events = RingBuffer<LandingEvent, kEventCapacity>;

  /// s: how far ahead of the controller's clock (clock()) a vehicle state, a
  /// vessel fix or a land-detector message may be stamped before it is refused
  /// with TimeInFuture. A host clock glitch stamping one input far ahead would
  /// otherwise be accepted and make every later real input of that stream
  /// TimeOutOfOrder (for the land detector: hold a bogus "contact" with the
  /// stale-contact timeout never firing). 0.5 s is far more than any lead of a
  /// real input over the last step (a state pushed just before step(), a
  /// 250 Hz state stream between 50 Hz steps) and far less than any harm.
  static constexpr double kMaxFutureStampS = 0.5;

  LandingController(const Layout& layout, const Params& params = Params()) noexcept
      : p_(params),
        fusion_(layout, params.camera, params.fusion),
        pad_(params.pad_tracker),
        pad_ff_(feedforward_tracker_params(params)),
        heave_(params.heave),
        deck_(params.deck_predictor),
        deck_acc_(params.deck_accel_predictor),
        sway_(sway_params(params)),
        sway_before_(sway_),
        pi_(params.pi),
        comp_(params.compensation),
        search_(params.search),
        slanted_(derived_slanted(params)),
        stepper_(derived_steps(params)) {
    error_ = p_.validate();
    if (!error_.ok()) {
      config_status_ = Status::InvalidParams;
    } else if (fusion_.config_status() != Status::Ok) {
      config_status_ = fusion_.config_status();
    }
    reset();
  }

  /// Ok, InvalidParams (see params_error()) or InvalidLayout. When not Ok,
  /// every input is refused and step() holds the vehicle where it is.
  [[nodiscard]] Status config_status() const noexcept { return config_status_; }
  [[nodiscard]] ParamsError params_error() const noexcept { return error_; }
  [[nodiscard]] const Params& params() const noexcept { return p_; }

  /// Back to Rendezvous with every estimate forgotten (the history too).
  void reset() noexcept {
    machine_.reset(LandingState::Rendezvous);
    history_.clear();
    pad_.reset();
    pad_ff_.reset();
    heave_.reset();
    deck_.reset();
    deck_acc_.reset();
    sway_.reset();
    sway_before_ = sway_;
    pi_.reset();
    search_.stop();
    events_.clear();
    retries_ = 0;
    t_last_step_ = kNaN;
    t_state_entry_ = kNaN;
    t_last_vision_ = -kInf;
    t_last_frame_ = kNaN;
    frames_seen_ = frames_missed_ = frames_centred_ = 0;
    seen_in_state_ = false;
    placed_ = false;
    time_placed_ = Scalar(0);
    have_vessel_fix_ = false;
    have_meas_ = false;
    v_mean_ok_ = false;
    t_v_mean_ = std::numeric_limits<double>::quiet_NaN();
    pad_v_mean_.setZero();
    contact_ = false;
    t_contact_since_ = kNaN;
    t_contact_msg_ = kNaN;
    t_dead_zone_ = kNaN;
    dead_zone_run_ = 0;
    floor_vz_ = kNaN;
    last_sp_ = Setpoint<Scalar>{};
    yaw_initialised_ = false;
    tags_used_ = 0;
    comp_phase_ = 0;
    backoff_reason_ = BackoffReason::None;
    off_pad_ = false;
    z_off_pad_ = std::numeric_limits<Scalar>::infinity();
    last_fusion_ = FusionResultT{};
  }

  // ---------------------------------------------------------------- inputs

  /// The controller's clock: the later of the last step() time and the
  /// newest accepted vehicle state's stamp; NaN before either (then, and after
  /// reset(), there is no clock and no input is refused as TimeInFuture).
  [[nodiscard]] TimeS clock() const noexcept {
    TimeS c = t_last_step_;
    if (!history_.empty() && !(history_.newest().t <= c)) c = history_.newest().t;  // also when c is NaN
    return c;
  }

  /// The host's vehicle state estimate (NED, FRD attitude), at any rate
  /// (50-250 Hz typical). Kept in a history for latency compensation.
  /// Returns what VehicleHistory::push returns (TimeNonFinite, NonFinite,
  /// InvalidRotation, TimeOutOfOrder, TimeRepeated, Ok), and TimeInFuture,
  /// nothing changed, for a state stamped more than kMaxFutureStampS after
  /// clock() — checked once step() has run (before the first step() there is
  /// no clock: the host may push its states first and start stepping later).
  [[nodiscard]] Status push_vehicle_state(const State& s) noexcept {
    if (config_status_ != Status::Ok) return config_status_;
    if (std::isfinite(s.t) && !std::isnan(t_last_step_) && s.t > clock() + kMaxFutureStampS) {
      return Status::TimeInFuture;
    }
    return history_.push(s);
  }

  /// One camera frame: the tags detected in the image exposed at
  /// `t_exposure` (an empty span: a frame without the pad). Fused with the
  /// configured method and fed to the trackers. Returns the fusion's or the
  /// placement's status (EmptyInput for a frame without a usable pose).
  [[nodiscard]] Status push_tags(TimeS t_exposure, Span<Observation> tags) noexcept {
    if (config_status_ != Status::Ok) return config_status_;
    const Status order = check_frame_stamp(t_exposure);
    if (order != Status::Ok) return order;
    t_last_frame_ = t_exposure;
    const Transform3<Scalar>* prior = nullptr;
    Transform3<Scalar> prior_pose;
    if (last_fusion_.ok() && t_exposure - t_last_vision_ < Scalar(0.5)) {
      prior_pose = last_fusion_.camera_T_platform;
      prior = &prior_pose;
    }
    last_fusion_ = fusion_.fuse(tags, prior);
    if (!last_fusion_.ok() || last_fusion_.ambiguous) {
      count_frame(false);
      return last_fusion_.ok() ? Status::AmbiguousPose : last_fusion_.status;
    }
    return accept_pose(t_exposure, last_fusion_.camera_T_platform, last_fusion_.covariance, last_fusion_.n_used);
  }

  /// One camera frame as an already fused pad pose (`camera_T_platform`,
  /// covariance in [dt, dtheta] order, camera frame), e.g. from another
  /// detector. `n_tags` is informative. Besides the time statuses of
  /// push_tags: NonFinite for a NaN/Inf in the pose or the covariance,
  /// InvalidArgument for a covariance that is not symmetric positive
  /// semi-definite (to round-off), InvalidRotation, GateRejected, ...; a
  /// refused pose leaves the pad track unchanged and counts as a missed frame.
  [[nodiscard]] Status push_pad_pose(TimeS t_exposure, const Transform3<Scalar>& camera_T_platform,
                                     const Mat6<Scalar>& covariance, int n_tags = 1) noexcept {
    if (config_status_ != Status::Ok) return config_status_;
    const Status order = check_frame_stamp(t_exposure);
    if (order != Status::Ok) return order;
    t_last_frame_ = t_exposure;
    if (!camera_T_platform.matrix().allFinite() || !covariance.allFinite()) {
      count_frame(false);
      return Status::NonFinite;
    }
    if (!is_covariance(covariance)) {
      count_frame(false);
      return Status::InvalidArgument;
    }
    return accept_pose(t_exposure, camera_T_platform, covariance, n_tags);
  }

  /// One ultrasonic reading along the sensor axis (m) taken at t. Returns
  /// TimeNonFinite, NonFinite, the vehicle history's status at t
  /// (NotInitialized, TimeTooOld, TimeInFuture), else HeaveFilter::update_range's.
  /// The reading's input checks (HeaveFilter::check_range) come first: a
  /// refused reading (time statuses, InvalidArgument, InDeadZone, OutOfRange,
  /// TiltTooLarge) leaves the heave filter untouched but for its counters;
  /// only a reading that reaches the gate predicts the filter to t.
  [[nodiscard]] Status push_range(TimeS t, Scalar range_m) noexcept {
    if (config_status_ != Status::Ok) return config_status_;
    if (!std::isfinite(t)) return Status::TimeNonFinite;
    if (!std::isfinite(range_m)) return Status::NonFinite;
    State at;
    const Status hs = history_.at(t, at);
    if (hs != Status::Ok) return hs;
    const Mat3<Scalar> R = at.world_q_body.toRotationMatrix();
    const Scalar tilt = std::acos(std::clamp(R(2, 2), Scalar(-1), Scalar(1)));
    if (heave_.check_range(t, range_m, tilt) == Status::Ok && heave_.initialized() && t >= heave_.time()) {
      static_cast<void>(heave_.predict(t, vertical_accel(at)));
    }
    const Status s = heave_.update_range(t, range_m, tilt);
    if (accepted(s) || s == Status::TimeGap) feed_deck_predictor(at);
    if (s == Status::InDeadZone) {  // blind: within the dead zone
      if (!(t_dead_zone_ >= t)) t_dead_zone_ = t;
      if (dead_zone_run_ < p_.contact_dead_zone_readings) ++dead_zone_run_;
    } else if (heave_.last_range_time() == t || s == Status::GateRejected) {
      dead_zone_run_ = 0;  // a reading above the dead zone reached the filter
    }
    return s;
  }

  /// The vessel's GNSS position (NED, m; metres of error) for the rendezvous.
  /// Returns TimeNonFinite, NonFinite, InvalidArgument (a component of
  /// kMaxCoordinateM or more), TimeInFuture (stamped more than
  /// kMaxFutureStampS after clock()), TimeOutOfOrder, TimeRepeated — the fix
  /// ignored — or Ok.
  [[nodiscard]] Status push_vessel_fix(TimeS t, const Vec3<Scalar>& p_ned) noexcept {
    if (config_status_ != Status::Ok) return config_status_;
    if (!std::isfinite(t)) return Status::TimeNonFinite;
    if (!p_ned.allFinite()) return Status::NonFinite;
    if (!components_below(p_ned, kMaxCoordinateM)) return Status::InvalidArgument;
    if (in_future(t)) return Status::TimeInFuture;
    if (have_vessel_fix_) {
      const Status o = check_stamp_order(t, t_vessel_fix_);
      if (o != Status::Ok) return o;
    }
    vessel_fix_ = p_ned;
    t_vessel_fix_ = t;
    have_vessel_fix_ = true;
    return Status::Ok;
  }

  /// The host's land detector (PX4: vehicle_land_detected.ground_contact) at t.
  /// A contact is held until a newer message or land_detector_timeout_s, and
  /// counts toward touchdown (LandingSnapshot::contact: Compensation ->
  /// Landing, motors off) only while it is consistent with the vehicle's own
  /// height estimates: estimated gear height above the deck at most
  /// Params::contact_max_height_m, or Params::contact_dead_zone_readings
  /// consecutive range readings in the dead zone, the newest within
  /// Params::contact_dead_zone_age_s, none accepted above it since. A
  /// contact reported while the estimates say the vehicle is higher is ignored
  /// (telemetry: contact_reported true, contact_counted false). In Landing
  /// (the motors already at minimum) the reported contact alone confirms the
  /// touchdown.
  /// Returns TimeNonFinite, TimeInFuture (stamped more than kMaxFutureStampS
  /// after clock(): a "contact" from the future would hold forever and lead
  /// to Landing, motors off, in the air), TimeOutOfOrder — the message
  /// ignored — or Ok (a repeated stamp is taken: the newer message wins).
  /// A message accepted before there was a clock and found later than
  /// step()'s t + kMaxFutureStampS is forgotten by that step.
  [[nodiscard]] Status push_land_detector(TimeS t, bool contact) noexcept {
    if (config_status_ != Status::Ok) return config_status_;
    if (!std::isfinite(t)) return Status::TimeNonFinite;
    if (in_future(t)) return Status::TimeInFuture;
    if (!std::isnan(t_contact_msg_)) {
      const Status o = check_stamp_order(t, t_contact_msg_);
      if (o == Status::TimeOutOfOrder) return o;
    }
    t_contact_msg_ = t;
    if (contact && !contact_) t_contact_since_ = t;
    contact_ = contact;
    return Status::Ok;
  }

  // ---------------------------------------------------------------- step

  /// One control step at time t (monotonic). Always returns a finite setpoint.
  [[nodiscard]] Setpoint<Scalar> step(TimeS t) noexcept {
    Setpoint<Scalar> sp = last_sp_;
    sp.state = machine_.state();
    if (config_status_ != Status::Ok) {
      sp.status = config_status_;
      return hold_current(sp);
    }
    if (!std::isfinite(t)) {
      sp.status = Status::TimeNonFinite;
      return sp;
    }
    if (!std::isnan(t_last_step_) && t < t_last_step_) {
      sp.status = Status::TimeOutOfOrder;
      return sp;
    }
    State now;
    const Status vs = history_.at(t, now);
    if (vs != Status::Ok) {
      // No vehicle state, or the newest is older than the history may extrapolate: hold.
      sp.status = history_.empty() ? Status::NotInitialized : Status::TimeTooOld;
      if (!history_.empty()) {
        now = history_.newest();
      } else {
        return sp;  // nothing to hold yet: valid == false
      }
    }
    const Scalar dt = std::isnan(t_last_step_) ? Scalar(0) : Scalar(t - t_last_step_);
    t_last_step_ = t;
    now_ = now;
    if (!yaw_initialised_) {
      yaw_hold_ = yaw_from_rotation<Scalar>(now.world_q_body.toRotationMatrix());
      yaw_sp_ = yaw_hold_;
      yaw_initialised_ = true;
    }
    if (std::isnan(t_state_entry_)) enter(LandingState::Rendezvous, t);
    forget_future_inputs(t);
    if (!std::isnan(t_contact_msg_) && t - t_contact_msg_ > p_.land_detector_timeout_s) contact_ = false;

    estimate(t);
    snapshot(t);
    const auto holds = [this](LandingGuard g) { return guard_holds(g, snap_, p_.fsm); };
    const LandingState from = machine_.state();
    const LandingTransition* row = machine_.step(kLandingTable, holds);
    if (row != nullptr) {
      if (is_retry(*row)) ++retries_;
      LandingEvent e;
      e.t = t;
      e.from = from;
      e.to = row->to;
      e.reason = row->guard;
      e.value = reason_value(row->guard, snap_);
      events_.push(e);
      enter(row->to, t);
    }
    sp = setpoint(t, dt);
    if (vs != Status::Ok) sp.status = Status::TimeTooOld;  // flown on the newest (stale) vehicle state
    last_sp_ = sp;
    return sp;
  }

  // ---------------------------------------------------------------- introspection

  [[nodiscard]] LandingState state() const noexcept { return machine_.state(); }
  /// Transitions taken, oldest first (the newest kEventCapacity).
  [[nodiscard]] const Events& events() const noexcept { return events_; }
  [[nodiscard]] int retries() const noexcept { return retries_; }
  /// What the current state is waiting for, in words.
  const char* waiting_for(char* buf, std::size_t n) const noexcept { return deckland::waiting_for(state(), buf, n); }
  [[nodiscard]] const LandingSnapshot& snapshot() const noexcept { return snap_; }
  [[nodiscard]] const FusionResultT& last_fusion() const noexcept { return last_fusion_; }
  [[nodiscard]] const HeaveFilter<Scalar>& heave_filter() const noexcept { return heave_; }
  [[nodiscard]] const PadTracker<Scalar>& pad_tracker() const noexcept { return pad_; }
  [[nodiscard]] const DeckPredictor<Scalar>& deck_predictor() const noexcept { return deck_; }
  [[nodiscard]] const DeckAccelPredictor<Scalar>& deck_accel_predictor() const noexcept { return deck_acc_; }
  [[nodiscard]] const LandingTelemetry<Scalar>& telemetry() const noexcept { return tel_; }

 private:
  // The slanted descent ends at the tracking height and the altitude steps
  // stop at the tracking and search heights of the state machine: one value each.
  static SlantedDescentParams<Scalar> derived_slanted(const Params& p) noexcept {
    SlantedDescentParams<Scalar> s = p.slanted;
    s.end_height_above_deck_m = Scalar(p.fsm.tracking_height_m);
    return s;
  }
  static AltitudeStepParams<Scalar> derived_steps(const Params& p) noexcept {
    AltitudeStepParams<Scalar> s = p.steps;
    s.min_height_above_deck_m = Scalar(p.fsm.tracking_height_m);
    s.max_height_above_deck_m = Scalar(p.fsm.search_height_m);
    return s;
  }

  static constexpr Scalar kNaN = std::numeric_limits<Scalar>::quiet_NaN();
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  // ------------------------------------------------------------ inputs

  // Stamped more than kMaxFutureStampS after the clock (false while there is none).
  [[nodiscard]] bool in_future(TimeS t) const noexcept {
    const TimeS c = clock();
    return !std::isnan(c) && t > c + kMaxFutureStampS;
  }

  // A land-detector message or vessel fix taken before there was a clock and
  // stamped after t + kMaxFutureStampS is a clock glitch: forgotten, so that
  // the stream is not locked out and no bogus contact is held.
  void forget_future_inputs(TimeS t) noexcept {
    if (!std::isnan(t_contact_msg_) && t_contact_msg_ > t + kMaxFutureStampS) {
      t_contact_msg_ = kNaN;
      t_contact_since_ = kNaN;
      contact_ = false;
    }
    if (have_vessel_fix_ && t_vessel_fix_ > t + kMaxFutureStampS) have_vessel_fix_ = false;
  }

  // A reported contact agrees with the vehicle's own vertical estimates (see push_land_detector()).
  [[nodiscard]] bool contact_consistent(TimeS t) const noexcept {
    if (std::isfinite(height_) && height_ <= p_.contact_max_height_m) return true;
    if (dead_zone_run_ < p_.contact_dead_zone_readings) return false;
    if (std::isnan(t_dead_zone_) || t - t_dead_zone_ > double(p_.contact_dead_zone_age_s)) return false;
    return !(heave_.last_range_time() > t_dead_zone_);  // no reading above the dead zone since
  }

  Status check_frame_stamp(TimeS t_exposure) const noexcept {
    if (!std::isfinite(t_exposure)) return Status::TimeNonFinite;
    if (!std::isnan(t_last_frame_)) {
      const Status o = check_stamp_order(t_exposure, t_last_frame_);
      if (o != Status::Ok) return o;
    }
    if (history_.empty()) return Status::NotInitialized;
    const TimeS t_now = history_.newest().t;
    return check_stamp_age(t_exposure, t_now, p_.max_image_age_s, 0.1);
  }

  // frames in a row, saturated at kMaxFrameCount (no signed overflow over a long flight)
  static constexpr int kMaxFrameCount = 1000000000;
  static void count_up(int& n) noexcept {
    if (n < kMaxFrameCount) ++n;
  }
  void count_frame(bool good) noexcept {
    if (good) {
      count_up(frames_seen_);
      frames_missed_ = 0;
    } else {
      count_up(frames_missed_);
      frames_seen_ = 0;
      frames_centred_ = 0;
    }
  }

  Status accept_pose(TimeS t_exposure, const Transform3<Scalar>& camera_T_platform, const Mat6<Scalar>& cov,
                     int n_tags) noexcept {
    // Latency compensation: the vehicle state at exposure; the paper: the newest one.
    State at;
    Status hs = Status::Ok;
    if (p_.latency_compensation) {
      hs = history_.at(t_exposure, at);
    } else {
      at = history_.newest();
      at.t = t_exposure;
    }
    if (hs != Status::Ok) {
      count_frame(false);
      return hs;
    }
    PadInWorld<Scalar> m;
    const Status ws = pad_in_world<Scalar>(camera_T_platform, cov, p_.body_T_camera, at, m);
    if (ws != Status::Ok) {
      count_frame(false);
      return ws;
    }
    // the host's attitude and position noise, which the camera's covariance does not know
    {
      const Scalar r = m.e_world_m.norm();
      const Vec3<Scalar> u = r > Scalar(1e-6) ? Vec3<Scalar>(m.e_world_m / r) : Vec3<Scalar>::UnitZ();
      const Scalar s_att = p_.attitude_sd_rad * r;
      m.cov_e_world += s_att * s_att * (Mat3<Scalar>::Identity() - u * u.transpose()) +
                       p_.vehicle_position_sd_m * p_.vehicle_position_sd_m * Mat3<Scalar>::Identity();
    }
    const std::uint32_t retracted_before = pad_.retractions();
    const TimeS t_fused_before = pad_.last_update_s();
    const Status track_status = pad_.update(m);
    const bool retracted = pad_.retractions() != retracted_before;
    if (retracted) take_back_sway(t_fused_before);
    Status ts = track_status;
    if (ts == Status::GateRejected && !p_.gate_pad_measurements) ts = Status::Ok;
    if (!accepted(ts)) {
      count_frame(false);
      return ts;
    }
    feed_feedforward_track(m, track_status, retracted);
    meas_ = m;
    meas_vehicle_ = at;
    tel_.last_pad_measurement_m = m.p_pad_world_m;
    tel_.last_pad_measurement_t = t_exposure;
    have_meas_ = true;
    t_last_vision_ = t_exposure;
    tags_used_ = n_tags;
    seen_in_state_ = true;
    count_frame(true);
    // the height from vision, carried to the newest vehicle state, into the heave filter
    const State& newest = history_.newest();
    if (!heave_.initialized() || newest.t > heave_.time()) {
      const Mat3<Scalar> R_now = newest.world_q_body.toRotationMatrix();
      const Scalar z_sensor_now = newest.p_world_m.z() + (R_now * p_.body_t_range_sensor).z();
      Scalar deck_z = m.p_pad_world_m.z();
      Scalar sd = std::sqrt(std::max(m.cov_e_world(2, 2), Scalar(0))) + p_.vision_height_sd_floor_m;
      if (heave_.initialized()) {
        const Scalar lag = Scalar(newest.t - t_exposure);
        deck_z += heave_.deck_velocity_z(meas_vehicle_.v_world_mps.z()) * lag;
        sd += Scalar(0.5) * std::abs(heave_.a_deck_z_mps2()) * lag * lag;
      }
      const Scalar distance = deck_z - z_sensor_now;
      const Scalar sd_used = std::min(sd, Scalar(1.5));
      // Predict with the newest vehicle state unless the distance fails the input checks (as
      // push_range): a NaN, negative or far distance moves nothing. A valid one that a fresh range
      // reading supersedes still advances the filter on the vehicle's acceleration (sampled at the
      // frame rate as well as the range rate).
      if (heave_.initialized() && heave_.check_vision_input(newest.t, distance, sd_used) == Status::Ok) {
        static_cast<void>(heave_.predict(newest.t, vertical_accel(newest)));
      }
      const Status hv = heave_.update_vision(newest.t, distance, sd_used);
      if (accepted(hv) || hv == Status::TimeGap) feed_deck_predictor(newest);
    }
    return Status::Ok;
  }

  // A fresh track whose velocity is known goes into the pad's mean velocity: the running average
  // over the first pad_mean_velocity_tau_s, then a first-order low-pass of that time constant.
  void update_pad_mean_velocity(TimeS t, const Vec2<Scalar>& v) noexcept {
    if (!v_mean_ok_) {
      pad_v_mean_ = v;
      t_v_mean0_ = t;
    } else {
      const Scalar dt_v = Scalar(std::max(t - t_v_mean_, 0.0));
      const Scalar span = std::min(p_.pad_mean_velocity_tau_s, Scalar(t - t_v_mean0_));
      if (span > Scalar(0)) pad_v_mean_ += std::min(dt_v / span, Scalar(1)) * (v - pad_v_mean_);
    }
    v_mean_ok_ = pad_v_mean_.allFinite();
    if (!v_mean_ok_) pad_v_mean_.setZero();
    t_v_mean_ = t;
  }

  // The pad's mean horizontal velocity (zero until there is one): the drift the sway is taken about.
  Vec2<Scalar> mean_pad_velocity() const noexcept { return v_mean_ok_ ? pad_v_mean_ : Vec2<Scalar>::Zero(); }

  // The feed-forward track (Params::feedforward_accel_sd_mps2): the pad tracker's settings with a more
  // agile acceleration (when the sd is 0 the track is not run), and no gate of its own: the main
  // track's gates decide what it sees (it is fed the main track's heading: its own heading gate
  // never refuses).
  static PadTrackerParams<Scalar> feedforward_tracker_params(const Params& p) noexcept {
    PadTrackerParams<Scalar> q = p.pad_tracker;
    if (p.feedforward_accel_sd_mps2 > Scalar(0)) {
      q.accel_sd_mps2 = p.feedforward_accel_sd_mps2;
      q.accel_tau_s = p.feedforward_accel_tau_s;
    }
    q.gate_nis = std::numeric_limits<Scalar>::max();
    return q;
  }
  // A measurement the main track took (track_status: what its update() answered) into the feed-forward
  // track: not one its gate refused (taken only because gate_pad_measurements is off: the main track
  // was not corrected by it either). When the main track restarts, this one does: the main track keeps
  // its motion through a restart, this one starts from rest and is not fed forward until it has had
  // feedforward_accel_tau_s of measurements (feedforward_track_current). A position the main track
  // retracted on this one (retracted) this one retracts too: it was fed it.
  void feed_feedforward_track(const PadInWorld<Scalar>& m, Status track_status, bool retracted) noexcept {
    if (!(p_.feedforward_accel_sd_mps2 > Scalar(0)) || !p_.velocity_feedforward) return;
    if (track_status != Status::Ok && track_status != Status::Reinitialized) return;
    if (track_status == Status::Reinitialized) pad_ff_.reset();
    if (retracted) static_cast<void>(pad_ff_.retract_last());
    // with the main track's heading (its own would refuse the whole pose while it lags a heading
    // the main track just restarted on; only its acceleration is used)
    PadInWorld<Scalar> m_ff = m;
    m_ff.pad_yaw_rad = pad_.yaw_at(m.t_exposure);
    // (its own restart: the main track's clock moved on through frames it refused, past max_gap_s)
    if (pad_ff_.update(m_ff) == Status::Reinitialized) t_ff_start_ = m.t_exposure;
  }
  // The feed-forward track holds the last accepted measurement, has had feedforward_accel_tau_s of them
  // since its start, and its acceleration is finite (switched off, it is never fed: never initialised).
  [[nodiscard]] bool feedforward_track_current() const noexcept {
    return pad_ff_.initialised() && pad_ff_.last_update_s() == t_last_vision_ &&
           t_last_vision_ - t_ff_start_ >= p_.feedforward_accel_tau_s && pad_ff_.acceleration().allFinite();
  }

  // The two sway predictors and what feed_sway() keeps beside them: copied whole before each feed, so
  // that a track update the track then retracts comes back out of them too (take_back_sway()).
  struct SwayModels {
    explicit SwayModels(const DeckPredictorParams<Scalar>& q) noexcept
        : axis{DeckPredictor<Scalar>(q), DeckPredictor<Scalar>(q)} {}
    void reset() noexcept {
      axis[0].reset();
      axis[1].reset();
      mean_ok = false;
      skips = 0;
      t_fed = std::numeric_limits<double>::quiet_NaN();
    }
    DeckPredictor<Scalar> axis[2];
    Vec2<Scalar> mean = Vec2<Scalar>::Zero();  ///< the pad's moving mean position at t_fed
    bool mean_ok = false;
    int skips = 0;  ///< consecutive track updates kept out of the models
    TimeS t_fed = std::numeric_limits<double>::quiet_NaN();  ///< the track update fed last
  };

  // The sway predictors run with the deck predictor's settings, but a vision gap of up to 5 s does not
  // restart their history (it is bridged by interpolation when the pad is seen again): they are needed
  // most after dropouts, and a restart would cost them warmup_s of continuous input again.
  static DeckPredictorParams<Scalar> sway_params(const Params& p) noexcept {
    DeckPredictorParams<Scalar> q = p.deck_predictor;
    q.max_gap_s = std::max(q.max_gap_s, std::min(5.0, 1e4 * q.sample_period_s));
    return q;
  }

  // The pad's horizontal wave motion into the sway predictors: at each new track update, the track's
  // position about a mean that moves with the mean velocity (pad_v_mean_) and is pulled toward the
  // track with pad_mean_velocity_tau_s, so a drift or a transit leaves no ramp in what the AR models see.
  void feed_sway(TimeS t_update) noexcept {
    if (!p_.sway_prediction || !(t_update > sway_.t_fed || std::isnan(sway_.t_fed))) return;
    const Vec2<Scalar> p = pad_.position_at(t_update);
    if (!p.allFinite()) return;
    if (p_.pad_tracker.retract_window_s > 0.0) sway_before_ = sway_;
    const Vec2<Scalar> v = mean_pad_velocity();
    const Scalar dt = std::isnan(sway_.t_fed) ? Scalar(0) : Scalar(t_update - sway_.t_fed);
    if (!sway_.mean_ok || !(dt <= p_.pad_mean_velocity_tau_s)) {
      sway_.mean = p;
    } else {
      const Vec2<Scalar> ahead = sway_.mean + dt * v;
      sway_.mean = ahead + std::min(dt / p_.pad_mean_velocity_tau_s, Scalar(1)) * (p - ahead);
    }
    sway_.mean_ok = sway_.mean.allFinite();
    if (!sway_.mean_ok) return;
    // a track update that jumps from the models' own short prediction (a false detection the track took:
    // no sea moves a pad 0.3 m in a frame or two) is kept out of their history, up to Params::sway_max_skips in a row
    const bool consecutive = !std::isnan(sway_.t_fed) && t_update - sway_.t_fed <= p_.sway_gate_max_gap_s;
    bool jump = false;
    for (int a = 0; a < 2 && consecutive && sway_.skips < p_.sway_max_skips; ++a) {
      Scalar q, vq;
      if (sway_.axis[a].healthy() && sway_.axis[a].predict(t_update, q, vq) == Status::Ok &&
          !(std::abs(p(a) - sway_.mean(a) - q) <= p_.sway_gate_m))
        jump = true;
    }
    sway_.t_fed = t_update;
    if (jump) {
      ++sway_.skips;
      return;
    }
    sway_.skips = 0;
    for (int a = 0; a < 2; ++a) static_cast<void>(sway_.axis[a].push(t_update, p(a) - sway_.mean(a)));
  }

  // The track retracted the update at t_retracted: if the sway models were fed it, back to them as they
  // were before (the update replacing it is fed at the next feed_sway()). An AR model's recursive least
  // squares cannot take a sample back; the copy can.
  void take_back_sway(TimeS t_retracted) noexcept {
    if (sway_.t_fed == t_retracted) sway_ = sway_before_;
  }

  // The pad's horizontal position and velocity at t from the sway predictors: false when they are not
  // healthy or cannot reach t (the horizon).
  bool predict_sway(TimeS t, Vec2<Scalar>& xy, Vec2<Scalar>& v_xy) const noexcept {
    if (!p_.sway_prediction || !sway_.mean_ok || !sway_.axis[0].healthy() || !sway_.axis[1].healthy()) return false;
    const Vec2<Scalar> v = mean_pad_velocity();
    for (int a = 0; a < 2; ++a) {
      Scalar q, vq;
      if (sway_.axis[a].predict(t, q, vq) != Status::Ok || !std::isfinite(q) || !std::isfinite(vq)) return false;
      // no sway larger than the model has seen: a false detection the track accepted leaves a spike in
      // its history that the AR iteration can ring into metres (the faults campaign's seed 1031)
      const Scalar bound = p_.sway_max_sd * sway_.axis[a].heave_sd_m() + Scalar(0.05);
      const Scalar dev = q - sway_.axis[a].mean_m();
      if (std::abs(dev) > bound) {
        q = sway_.axis[a].mean_m() + std::copysign(bound, dev);
        vq = Scalar(0);
      }
      xy(a) = sway_.mean(a) + Scalar(t - sway_.t_fed) * v(a) + q;
      v_xy(a) = v(a) + vq;
    }
    return xy.allFinite() && v_xy.allFinite();
  }

  // The vehicle's vertical acceleration for the heave filter; NaN ("not available") when unused,
  // non-finite, or beyond the filter's physical bound (a corrupt sample the filter would refuse).
  Scalar vertical_accel(const State& s) const noexcept {
    const Scalar a = s.a_world_mps2.z();
    return p_.use_vehicle_acceleration && std::isfinite(a) && std::abs(a) <= p_.heave.max_vehicle_accel_mps2 ? a
                                                                                                              : kNaN;
  }

  // Params::dead_zone_floor_age_s: in the final descent, with the deck predictor's fill in use, a
  // dead-zone reading heard lately puts the deck within the dead zone under the sensor: at most
  // heave.range_dead_zone_m below it (0.1 m under the gear with the default mounting), and never above
  // the gear (the gear rests on the deck or is over it).
  // - The floor: a fill above the gear is moved to it (height 0), and its downward speed raised to the
  //   vehicle's when the fill first crossed the gear in this descent: a deck that fell away from its
  //   prediction while the vehicle, descending, did not meet it falls at least as fast as the vehicle
  //   did. The speed is latched, not the vehicle's of each tick: that speed follows the deck speed fed
  //   forward, and raising one to the other would run both away (a unit test's ideal autopilot reached
  //   its speed limit in 0.1 s).
  // - The ceiling: a fill farther below the sensor than the dead zone reaches is moved up to its edge
  //   (height range_dead_zone_m - sensor_to_gear), its speed kept. Without it a deck that rose from its
  //   prediction was estimated up to 0.35 m under a gear 1-6 cm over it, and the setpoint, on that
  //   deck, pressed the gear onto it while the pad slid out from under it (all faults, seed 11058).
  // Called in the final descent only (estimate() tests it once).
  void bound_by_dead_zone(TimeS t, Scalar sensor_to_gear) noexcept {
    if (!(p_.dead_zone_floor_age_s > Scalar(0)) || !(t - t_dead_zone_ <= double(p_.dead_zone_floor_age_s))) return;
    const Scalar ceiling = p_.heave.range_dead_zone_m - sensor_to_gear;
    if (ceiling >= Scalar(0) && height_ > ceiling) {
      height_ = ceiling;
      deck_z_ = z_sensor_ + sensor_to_gear + ceiling;  // range_dead_zone_m under the sensor
      tel_.dead_zone_ceiling = true;
    } else if (height_ < Scalar(0)) {
      if (std::isnan(floor_vz_)) floor_vz_ = now_.v_world_mps.z();
      height_ = Scalar(0);
      deck_z_ = z_sensor_ + sensor_to_gear;
      if (floor_vz_ > deck_vz_) deck_vz_ = floor_vz_;
      rel_vz_ = now_.v_world_mps.z() - deck_vz_;
      tel_.dead_zone_floor = true;
    }
  }

  // The deck's NED down at the heave filter's time, into the predictor.
  void feed_deck_predictor(const State& at) noexcept {
    const Mat3<Scalar> R = at.world_q_body.toRotationMatrix();
    const Scalar z_sensor = at.p_world_m.z() + (R * p_.body_t_range_sensor).z();
    const Scalar z_deck = z_sensor + heave_.d_m();
    static_cast<void>(deck_.push(heave_.time(), z_deck));
    if (p_.deck_accel_prediction) static_cast<void>(deck_acc_.push(heave_.time(), z_deck));
  }

  // ------------------------------------------------------------ estimates

  void estimate(TimeS t) noexcept {
    tel_.dead_zone_floor = false;  // bound_by_dead_zone() sets them
    tel_.dead_zone_ceiling = false;
    const bool final_descent = machine_.state() == LandingState::Compensation && comp_phase_ == 2;
    if (!final_descent) floor_vz_ = kNaN;  // latched once per descent
    const Mat3<Scalar> R = now_.world_q_body.toRotationMatrix();
    const Scalar sensor_to_gear = p_.gear_bottom_z_body_m - p_.body_t_range_sensor.z();
    z_sensor_ = now_.p_world_m.z() + (R * p_.body_t_range_sensor).z();
    // heave: the filter predicted to now on a copy (the filter itself stays at its last measurement)
    heave_now_ = heave_.estimate_copy();
    heave_ok_ = heave_now_.initialized();
    if (heave_ok_ && t > heave_now_.time()) {
      heave_ok_ = heave_now_.predict(t, vertical_accel(now_)) == Status::Ok;
    }
    Scalar z_pred = kNaN, vz_pred = kNaN;
    if (heave_ok_ && p_.deck_prediction && p_.predictor_fills_range_gaps && !heave_.healthy(t) && deck_.healthy() &&
        deck_.predict(t, z_pred, vz_pred) == Status::Ok && std::isfinite(z_pred) && std::isfinite(vz_pred)) {
      // no range reading accepted lately: the filter dead-reckons (or leans on vision) on a deck
      // model that knows nothing of the waves (it runs a deck through the trough it is turning in,
      // and, without a measurement, takes the vehicle's own descent for the deck's). The wave
      // model's prediction instead (predictor_fills_range_gaps).
      deck_z_ = z_pred;
      deck_vz_ = vz_pred;
      rel_vz_ = now_.v_world_mps.z() - vz_pred;
      height_ = deck_z_ - z_sensor_ - sensor_to_gear;
      if (final_descent) bound_by_dead_zone(t, sensor_to_gear);
    } else if (heave_ok_) {
      deck_z_ = z_sensor_ + heave_now_.d_m();
      rel_vz_ = heave_now_.v_rel_z_mps();
      deck_vz_ = heave_now_.deck_velocity_z(now_.v_world_mps.z());
      height_ = heave_now_.d_m() - sensor_to_gear;
    } else if (have_meas_) {
      deck_z_ = meas_.p_pad_world_m.z();
      rel_vz_ = now_.v_world_mps.z();
      deck_vz_ = Scalar(0);
      height_ = deck_z_ - z_sensor_ - sensor_to_gear;
    } else if (std::isfinite(p_.deck_z_hint_m) || have_vessel_fix_) {
      deck_z_ = std::isfinite(p_.deck_z_hint_m) ? p_.deck_z_hint_m : vessel_fix_.z();
      rel_vz_ = kNaN;
      deck_vz_ = Scalar(0);
      height_ = deck_z_ - z_sensor_ - sensor_to_gear;
    } else {
      deck_z_ = rel_vz_ = deck_vz_ = height_ = kNaN;
    }
    // the pad horizontally
    tel_.sway_coasting = false;
    tel_.feedforward_track = false;
    const Vec2<Scalar> p_xy = now_.p_world_m.template head<2>();
    if (have_meas_) {
      // the Singer track up to max_pad_extrapolation_s, then the coast up to max_pad_follow_s: its mean
      // velocity plus the track's last velocity about it, decaying, blended into the sway prediction
      const TimeS t_last = pad_.last_update_s();
      const TimeS t_pred = std::min(t, t_last + double(p_.max_pad_extrapolation_s));
      const TimeS t_follow = std::min(t, t_last + double(p_.max_pad_follow_s));
      const Scalar sd_v = std::sqrt(std::max(pad_.covariance()(2, 2), pad_.covariance()(3, 3)));
      const bool v_sd_ok = sd_v < p_.feedforward_max_velocity_sd_mps;  // the track knows its velocity
      const Vec2<Scalar> v_track = pad_.velocity_at(t_pred);
      if (t <= t_pred && v_sd_ok) update_pad_mean_velocity(t, v_track);
      feed_sway(t_last);
      const bool coasting = p_.velocity_feedforward && v_mean_ok_ && t > t_pred;
      Vec2<Scalar> sway_xy = Vec2<Scalar>::Zero(), sway_v = Vec2<Scalar>::Zero();
      Scalar w_sway = Scalar(0);  // the weight of the sway prediction in the coast (0: sway_xy, sway_v unused)
      // The coast past max_pad_extrapolation_s: the mean velocity, plus the track's last velocity about
      // it decaying over Params::coast_decay_s, so that the velocity fed forward is continuous where the coast
      // starts (a step from the track's velocity to the mean drift, 0.8-1.3 m/s at sea state 4, had the
      // vehicle brake under a pad still swaying away from it: seven of eight missed pads at sea state 4).
      const Scalar s_coast = coasting ? Scalar(t_follow - t_pred) : Scalar(0);
      const Scalar decay = coasting ? Scalar(std::exp(-s_coast / p_.coast_decay_s)) : Scalar(1);
      // (a velocity the track does not know, a restart's, is not carried into the coast)
      const bool v_trusted = v_sd_ok && v_track.allFinite();
      const Vec2<Scalar> dv_coast = v_trusted ? Vec2<Scalar>(v_track - pad_v_mean_) : Vec2<Scalar>::Zero();
      const Vec2<Scalar> v_coast = pad_v_mean_ + decay * dv_coast;
      if (p_.latency_compensation) {
        pad_xy_ = pad_.position_at(t_pred);
        if (coasting) pad_xy_ += s_coast * pad_v_mean_ + p_.coast_decay_s * (Scalar(1) - decay) * dv_coast;
        // past max_pad_extrapolation_s the wave model of the pad's sway takes over the coast (blended in over
        // Params::sway_blend_s): at sea state 4 its 1-s prediction is 0.16 m off, the track's coast 0.24 m, at 2 s 0.23 m
        // against 0.53 m (deckland-deck-prediction --sway)
        if (coasting && predict_sway(t_follow, sway_xy, sway_v)) {
          w_sway = std::clamp(Scalar(t - t_pred) / p_.sway_blend_s, Scalar(0), Scalar(1));
          tel_.sway_coasting = true;
          pad_xy_ += w_sway * (sway_xy - pad_xy_);
        }
        pad_yaw_ = pad_.yaw_at(t_pred);
      } else {
        // the paper: the latest measured error, as measured, applied to the present position
        pad_xy_ = p_xy + meas_.e_world_m.template head<2>();
        pad_yaw_ = meas_.pad_yaw_rad;
      }
      const bool v_known = v_sd_ok && t - t_last <= double(p_.max_pad_follow_s);
      const bool ff = p_.velocity_feedforward && v_known;
      pad_v_ = !ff                    ? Vec2<Scalar>::Zero()
               : !coasting            ? v_track
               : w_sway > Scalar(0)   ? Vec2<Scalar>(v_coast + w_sway * (sway_v - v_coast))
                                      : v_coast;
      tel_.feedforward_track = ff && !coasting && feedforward_track_current();
      pad_a_ = !ff || coasting          ? Vec2<Scalar>::Zero()
               : tel_.feedforward_track ? pad_ff_.acceleration_at(t_pred)
                                        : pad_.acceleration_at(t_pred);
      e_xy_ = pad_xy_ - p_xy;
    } else {
      pad_xy_ = p_xy;
      pad_yaw_ = yaw_hold_;
      pad_v_.setZero();
      pad_a_.setZero();
      e_xy_.setConstant(kNaN);
    }
    const Vec2<Scalar> place = pad_xy_ + p_.placement.distance_m * bow_direction_ned<Scalar>(pad_yaw_);
    placement_error_ = have_meas_ ? (place - p_xy).norm() : kNaN;
    tel_.height_m = height_;
    tel_.rel_vz_mps = rel_vz_;
    tel_.deck_z_m = deck_z_;
    tel_.deck_vz_mps = deck_vz_;
    tel_.pad_xy_m = have_meas_ ? pad_xy_ : Vec2<Scalar>::Constant(kNaN);
    tel_.pad_v_xy_mps = have_meas_ ? pad_.velocity() : Vec2<Scalar>::Constant(kNaN);
    tel_.pad_yaw_rad = have_meas_ ? pad_yaw_ : kNaN;
    tel_.horizontal_error_m = have_meas_ ? e_xy_.norm() : kNaN;
    tel_.tags_used = tags_used_;
    tel_.predictor_healthy = deck_.healthy();
    tel_.sway_predictor_healthy = sway_.axis[0].healthy() && sway_.axis[1].healthy();
    // as the previous step's setpoint left them (the state it was made in: machine_ has not stepped yet)
    const bool in_compensation = machine_.state() == LandingState::Compensation;
    tel_.compensation_phase = in_compensation ? comp_phase_ : 0;
    tel_.backoff_reason = in_compensation && comp_phase_ == 3 ? backoff_reason_ : BackoffReason::None;
    tel_.blind_hold = false;  // compensation_z() sets it
    tel_.deck_accel_predicted = false;  // ... and this
  }

  void snapshot(TimeS t) noexcept {
    LandingSnapshot& s = snap_;
    s.state = machine_.state();
    s.time_in_state_s = t - t_state_entry_;
    s.vessel_distance_m =
        have_vessel_fix_ ? double((vessel_fix_.template head<2>() - now_.p_world_m.template head<2>()).norm()) : kNaN;
    s.vision_age_s = t - t_last_vision_;
    s.pad_seen_since_entry = seen_in_state_;
    s.frames_seen = frames_seen_;
    s.frames_missed = frames_missed_;
    s.tags_seen = tags_used_;
    const double e = have_meas_ ? double(e_xy_.norm()) : kNaN;
    s.horizontal_error_m = e;
    // centred frames are counted per step on fresh vision (a frame-rate proxy at 20-50 Hz steps)
    if (frames_seen_ > 0 && e <= p_.fsm.centred_radius_m) {
      if (t_last_vision_ != t_centred_frame_) {
        count_up(frames_centred_);
        t_centred_frame_ = t_last_vision_;
      }
    } else if (!(e <= p_.fsm.centred_radius_m)) {
      frames_centred_ = 0;
    }
    s.frames_centred = frames_centred_;
    s.placed = placed_;
    s.placement_error_m = placement_error_;
    const Scalar dt = std::isnan(t_snap_) ? Scalar(0) : Scalar(t - t_snap_);
    t_snap_ = t;
    if (machine_.state() == LandingState::Initialization && placement_error_ <= p_.fsm.placement_tolerance_m &&
        t - t_last_vision_ <= p_.fsm.vision_stale_s) {
      time_placed_ += dt;
    } else {
      time_placed_ = Scalar(0);
    }
    s.time_placed_s = time_placed_;
    s.height_m = height_;
    // In the final descent the ultrasonic goes blind (dead zone) for the last
    // decimetre: the filter predicting on the vehicle's acceleration stays usable for that long.
    const bool blind_ok = machine_.state() == LandingState::Compensation && comp_phase_ == 2 && heave_ok_ &&
                          t - heave_.last_range_time() < Scalar(1.5);
    s.height_measured = heave_ok_ && heave_.healthy(t);
    s.heave_healthy = s.height_measured || blind_ok;
    tel_.heave_healthy = s.heave_healthy;
    heave_unhealthy_s_ = s.heave_healthy ? Scalar(0) : heave_unhealthy_s_ + dt;
    off_centre_s_ = e <= p_.fsm.compensation_lost_radius_m ? Scalar(0) : off_centre_s_ + dt;
    s.heave_unhealthy_s = heave_unhealthy_s_;
    s.off_centre_s = off_centre_s_;
    s.rel_vz_mps = rel_vz_;
    const bool counted = contact_ && (machine_.state() == LandingState::Landing || contact_consistent(t));
    s.contact = counted;
    s.contact_s = counted ? t - t_contact_since_ : 0.0;
    tel_.contact_reported = contact_;
    tel_.contact_counted = counted;
    s.retries = retries_;
    s.search_exhausted = search_exhausted_;
    s.at_search_height = at_search_height_;
  }

  // ------------------------------------------------------------ state entry

  void enter(LandingState s, TimeS t) noexcept {
    t_state_entry_ = t;
    // Ascending starts from a lost pad: only a frame taken after the climb began counts as seeing it
    // again (the frames of the last second before it would send it straight back to Tracking)
    seen_in_state_ = s != LandingState::Ascending && t - t_last_vision_ <= p_.fsm.vision_stale_s;
    const Vec2<Scalar> p_xy = now_.p_world_m.template head<2>();
    switch (s) {
      case LandingState::Rendezvous: break;
      case LandingState::Initialization:
        hold_xy_ = p_xy;
        time_placed_ = Scalar(0);
        break;
      case LandingState::Searching: {
        placed_ = false;
        search_exhausted_ = false;
        // centred on the best guess of the pad: its last measurement, else the vessel's fix (not
        // wherever Initialization left the vehicle: with the fix 6 m off and a 5 m GNSS jump, a
        // search centred there could start 12 m from the pad and time out on its 0.5 m steps)
        const Vec2<Scalar> centre =
            have_meas_ ? pad_xy_ : (have_vessel_fix_ ? Vec2<Scalar>(vessel_fix_.template head<2>()) : p_xy);
        static_cast<void>(search_.start(t, centre, p_xy));
        // the vessel's motion is followed from the fix it had at the start, or from its first fix after
        search_fix0_ = vessel_fix_.template head<2>();
        search_fix0_ok_ = have_vessel_fix_;
        break;
      }
      case LandingState::Tracking: {
        placed_ = true;
        pi_.reset();
        const Scalar deck = std::isfinite(deck_z_) ? deck_z_ : now_.p_world_m.z() + p_.start_height_m;
        slant_distance_ = have_meas_ ? e_xy_.norm() : Scalar(0);
        static_cast<void>(slanted_.start(now_.p_world_m.z(), deck - p_.gear_bottom_z_body_m, slant_distance_));
        break;
      }
      case LandingState::Hovering: hold_xy_ = last_sp_.position_ned.template head<2>(); break;
      case LandingState::Descending:
      case LandingState::Ascending:
        z_ref_ = last_sp_.valid ? last_sp_.position_ned.z() : now_.p_world_m.z();
        at_search_height_ = false;
        stepper_.reset();
        break;
      case LandingState::Compensation:
        comp_phase_ = 0;
        backoff_reason_ = BackoffReason::None;
        world_hold_ = false;
        deck_z_measured_ = kNaN;
        t_deck_measured_ = kNaN;
        h_ref_ = std::isfinite(height_) ? height_ : Scalar(1);
        t_hold_start_ = t;
        break;
      case LandingState::Landing: hold_xy_ = p_xy; break;
      case LandingState::Landed: hold_xy_ = p_xy; break;
      case LandingState::Aborted: hold_xy_ = have_meas_ ? pad_xy_ : p_xy; break;
    }
  }

  // ------------------------------------------------------------ setpoints

  Setpoint<Scalar> setpoint(TimeS t, Scalar dt) noexcept {
    Setpoint<Scalar> sp;
    sp.valid = true;
    sp.state = machine_.state();
    const Vec3<Scalar> p = now_.p_world_m;
    const Vec2<Scalar> p_xy = p.template head<2>();
    // NED z of the body origin that puts the gear `h` above the deck
    const auto z_for_height = [&](Scalar h) {
      const Scalar deck = std::isfinite(deck_z_) ? deck_z_ : p.z() + h + p_.gear_bottom_z_body_m;
      return deck - h - p_.gear_bottom_z_body_m;
    };
    Vec2<Scalar> xy = p_xy;
    Scalar z = p.z();
    Vec3<Scalar> vff = Vec3<Scalar>::Constant(kNaN);
    Vec3<Scalar> aff = Vec3<Scalar>::Constant(kNaN);
    bool align_yaw = false;
    update_off_pad(t);
    switch (machine_.state()) {
      case LandingState::Rendezvous:
        if (have_vessel_fix_) {
          xy = vessel_fix_.template head<2>();
          z = z_for_height(p_.rendezvous_height_m);
        }
        break;
      case LandingState::Initialization:
        if (have_meas_ && t - t_last_vision_ <= p_.fsm.vision_stale_s) {
          // Eqs. 10-11: in front of the pad, R along the bow
          const auto out = placement_setpoint<Scalar>(p_xy, e_xy_, pad_yaw_, p_.placement);
          xy = out.p_xy_sp_m;
          if (p_.velocity_feedforward) {
            set_xy(vff, pad_v_);
            set_xy(aff, horizontal_accel_ff());
          }
        } else {
          xy = hold_xy_;
        }
        z = z_for_height(p_.start_height_m);
        break;
      case LandingState::Searching: {
        const auto out = search_.step(t);
        xy = out.p_xy_sp_m;
        if (p_.search_follows_vessel && have_vessel_fix_) {
          if (!search_fix0_ok_) {
            search_fix0_ = vessel_fix_.template head<2>();
            search_fix0_ok_ = true;
          }
          xy += vessel_fix_.template head<2>() - search_fix0_;
        }
        search_exhausted_ = out.exhausted;
        if (p_.velocity_feedforward) set_xy(vff, out.v_xy_ff_mps);
        z = z_for_height(Scalar(p_.fsm.search_height_m));
        break;
      }
      case LandingState::Tracking: {
        xy = track_xy(p_xy, dt, vff, aff);
        // Eqs. 15-16: the reference falls with the remaining distance and never climbs back
        if (have_meas_) slant_distance_ = std::min(slant_distance_, e_xy_.norm());
        const auto out = slanted_.reference(slant_distance_);
        z = out.z_ref_m;
        align_yaw = true;
        break;
      }
      case LandingState::Hovering:
        xy = hold_xy_;
        if (p_.velocity_feedforward) {
          hold_xy_ += dt * pad_v_;  // hold relative to the drifting pad
          xy = hold_xy_;
          set_xy(vff, pad_v_);
        }
        z = last_sp_.valid ? last_sp_.position_ned.z() : p.z();
        break;
      case LandingState::Descending: {
        xy = track_xy(p_xy, dt, vff, aff);
        const Scalar deck = std::isfinite(deck_z_) ? deck_z_ : p.z() + Scalar(5);
        const auto out =
            stepper_.step(t, StepDirection::Descend, z_ref_, deck - p_.gear_bottom_z_body_m);
        z_ref_ = out.z_ref_m;
        z = z_ref_;
        align_yaw = true;
        break;
      }
      case LandingState::Ascending: {
        if (have_meas_ && t - t_last_vision_ <= p_.fsm.vision_stale_s) {
          xy = track_xy(p_xy, dt, vff, aff);
        } else {
          xy = last_sp_.valid ? Vec2<Scalar>(last_sp_.position_ned.template head<2>()) : p_xy;
          if (p_.velocity_feedforward) {  // climbing away from a pad under way: go on with it
            xy += dt * pad_v_;
            set_xy(vff, pad_v_);
          }
        }
        const Scalar deck = std::isfinite(deck_z_) ? deck_z_ : p.z() + Scalar(1);
        const Scalar ceiling = z_for_height(Scalar(p_.fsm.search_height_m));
        const auto out = stepper_.step(t, StepDirection::Ascend, z_ref_, deck - p_.gear_bottom_z_body_m);
        z_ref_ = std::max(out.z_ref_m, ceiling);
        // the climb-out: at once clear of the deck (below); the steps go on from there, never sinking
        if (deck_clearance_active()) z_ref_ = std::max(std::min(z_ref_, z_for_height(p_.min_deck_clearance_m)), ceiling);
        at_search_height_ = z_ref_ <= ceiling + Scalar(1e-6) || out.at_limit;
        z = z_ref_;
        // the steps' mean climb rate fed forward: without it the autopilot's position loop trails a
        // reference rising 0.5 m/s by ~0.5 m (MPC_Z_P = 1/s), over a deck that may be rising too
        if (p_.velocity_feedforward && !at_search_height_ && p_.steps.min_step_interval_s > 0.0) {
          vff(2) = -p_.steps.step_m / Scalar(p_.steps.min_step_interval_s);
        }
        break;
      }
      case LandingState::Compensation:
        xy = track_xy(p_xy, dt, vff, aff);
        z = compensation_z(t, dt, p, vff, aff);
        align_yaw = true;
        break;
      case LandingState::Landing:
        xy = p_.controlled_touchdown ? p_xy : hold_xy_;
        z = p.z() + p_.landing_drop_m;
        sp.motors_off = true;
        break;
      case LandingState::Landed:
        xy = p_xy;
        z = p.z();
        sp.motors_off = true;
        break;
      case LandingState::Aborted:
        xy = hold_xy_;
        z = z_for_height(p_.abort_height_m);
        break;
    }
    // Off the pad, the gear climbs to off_pad_clearance_m above the deck as it is now (a step of the
    // setpoint: the autopilot climbs at its own limit), following a rising deck up (in Compensation,
    // as its back-off, never a falling one down); the altitude steps go on from there.
    if (off_pad_) {
      Scalar floor = z_for_height(p_.off_pad_clearance_m);
      if (machine_.state() == LandingState::Compensation) floor = std::min(floor, z_off_pad_);
      z_off_pad_ = floor;
      if (!(z <= floor)) {
        z = floor;
        vff(2) = std::isfinite(deck_vz_) ? std::min(deck_vz_, Scalar(0)) : kNaN;
        aff(2) = kNaN;
        tel_.deck_accel_predicted = false;
      }
      if (machine_.state() == LandingState::Ascending || machine_.state() == LandingState::Descending)
        z_ref_ = std::min(z_ref_, z);
    }
    // Outside the touchdown states the gear stays min_deck_clearance_m above the deck as it is now,
    // rising with it: a retry starts low over a deck that can rise faster than the steps climb.
    if (deck_clearance_active() && machine_.state() != LandingState::Compensation &&
        machine_.state() != LandingState::Landing && machine_.state() != LandingState::Landed) {
      const Scalar floor = z_for_height(p_.min_deck_clearance_m);
      if (!(z <= floor)) {
        z = floor;
        if (std::isfinite(deck_vz_) && deck_vz_ < Scalar(0)) vff(2) = std::isfinite(vff(2)) ? std::min(vff(2), deck_vz_) : deck_vz_;
      }
    }
    // yaw: constant (the paper) or toward the vessel heading, rate-limited
    Scalar yaw_target = yaw_hold_;
    if (p_.yaw_mode == YawMode::AlignWithVessel && align_yaw && have_meas_) {
      yaw_target = wrap_angle<Scalar>(pad_yaw_ + p_.yaw_offset_rad);
    } else if (p_.yaw_mode == YawMode::AlignWithVessel) {
      yaw_target = yaw_sp_;
    }
    const Scalar max_step = p_.yaw_rate_limit_radps * dt;
    yaw_sp_ = wrap_angle<Scalar>(yaw_sp_ + std::clamp(wrap_angle<Scalar>(yaw_target - yaw_sp_), -max_step, max_step));
    // never a non-finite setpoint: fall back to holding the vehicle where it is
    if (!xy.allFinite()) xy = p_xy;
    if (!std::isfinite(z)) z = p.z();
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(vff(i))) vff(i) = kNaN;
      if (!std::isfinite(aff(i))) aff(i) = kNaN;
    }
    if (!std::isfinite(yaw_sp_)) yaw_sp_ = yaw_hold_;
    sp.position_ned = Vec3<Scalar>(xy.x(), xy.y(), z);
    sp.velocity_ff_ned = vff;
    sp.acceleration_ff_ned = aff;
    sp.yaw_rad = yaw_sp_;
    sp.status = Status::Ok;
    return sp;
  }

  static void set_xy(Vec3<Scalar>& v, const Vec2<Scalar>& xy) noexcept {
    v.x() = xy.x();
    v.y() = xy.y();
  }

  // off_pad_clearance_m: is the vehicle off the pad, or will it be within off_pad_lookahead_s at its
  // velocity relative to the pad's, or is the pad unseen for off_pad_vision_age_s? From
  // off_pad_radius_m out until back within half of it; in Tracking, Hovering, Descending, Ascending
  // and Compensation, with a pad estimate and a known deck height.
  void update_off_pad(TimeS t) noexcept {
    const LandingState s = machine_.state();
    const bool low_state = s == LandingState::Tracking || s == LandingState::Hovering ||
                           s == LandingState::Descending || s == LandingState::Ascending ||
                           s == LandingState::Compensation;  // the others fly at 5-8 m, or land
    if (!(p_.off_pad_clearance_m > Scalar(0)) || !have_meas_ || !std::isfinite(deck_z_) || !low_state) {
      off_pad_ = false;
    } else {
      const Vec2<Scalar> v_rel = pad_v_ - now_.v_world_mps.template head<2>();
      const Vec2<Scalar> e_ahead = e_xy_ + p_.off_pad_lookahead_s * v_rel;
      const Scalar d = e_ahead.allFinite() ? std::max(e_xy_.norm(), e_ahead.norm()) : e_xy_.norm();
      off_pad_ = off_pad_ ? !(d <= Scalar(0.5) * p_.off_pad_radius_m) : d > p_.off_pad_radius_m;
      if (!(t - t_last_vision_ <= p_.off_pad_vision_age_s)) off_pad_ = true;  // a predicted pad: maybe off it
    }
    if (!off_pad_) z_off_pad_ = std::numeric_limits<Scalar>::infinity();  // the next climb starts afresh
    tel_.off_pad_climb = off_pad_;
  }

  // min_deck_clearance_m is in force: switched on, and the deck's height is known.
  [[nodiscard]] bool deck_clearance_active() const noexcept {
    return p_.min_deck_clearance_m > Scalar(0) && std::isfinite(deck_z_);
  }

  // The horizontal acceleration fed forward: the pad's, times (1 + Params::autopilot_xy_vel_d_acc), the
  // share the autopilot's velocity-loop D term takes back off a vehicle that follows it.
  [[nodiscard]] Vec2<Scalar> horizontal_accel_ff() const noexcept {
    return (Scalar(1) + p_.autopilot_xy_vel_d_acc) * pad_a_;
  }

  // Horizontal tracking, Eq. 4 (PI), with the pad's velocity and acceleration fed forward.
  Vec2<Scalar> track_xy(const Vec2<Scalar>& p_xy, Scalar dt, Vec3<Scalar>& vff, Vec3<Scalar>& aff) noexcept {
    if (!have_meas_) return p_xy;
    const auto out = pi_.step(p_xy, e_xy_, dt);
    if (p_.velocity_feedforward) {
      set_xy(vff, pad_v_);
      set_xy(aff, horizontal_accel_ff());
    }
    return out.p_xy_sp_m;
  }

  // Vertical in Compensation: the paper's Eqs. 5-9, or deckland's timed touchdown; the phase it leaves,
  // and why it backs off (the next step's estimate() puts both into the telemetry).
  Scalar compensation_z(TimeS t, Scalar dt, const Vec3<Scalar>& p, Vec3<Scalar>& vff, Vec3<Scalar>& aff) noexcept {
    const int phase_in = comp_phase_;
    BackoffReason why = BackoffReason::None;
    const Scalar z = compensation_z_phases(t, dt, p, vff, aff, why);
    if (comp_phase_ != 3) backoff_reason_ = BackoffReason::None;
    else if (phase_in != 3) backoff_reason_ = why;
    return z;
  }

  // compensation_z(): why names the first rule that set phase 3 this tick (None if none did), but stale
  // vision in the final descent before any other (its off-pad rule's vision age, 1 s by default, is
  // vision_stale_s too, and is checked first). The rules only ever set phase 3: their order is the reason's.
  Scalar compensation_z_phases(TimeS t, Scalar dt, const Vec3<Scalar>& p, Vec3<Scalar>& vff, Vec3<Scalar>& aff,
                               BackoffReason& why) noexcept {
    why = BackoffReason::None;
    const bool in_final_descent = comp_phase_ == 2;
    const auto back_off = [&](BackoffReason r) {
      comp_phase_ = 3;
      if (why == BackoffReason::None) why = r;
    };
    if (!heave_ok_) return last_sp_.valid ? last_sp_.position_ned.z() : p.z();
    if (!p_.deck_prediction && !p_.velocity_feedforward) {
      // Eqs. 5-9 as published: relative descent at v_rel_des, no feed-forward
      const auto out = comp_.compute(p.z(), now_.v_world_mps.z(), heave_now_, p_.compensation_descent_mps);
      comp_phase_ = 0;
      return out.p_z_sp_m;
    }
    // deckland: a height reference over the deck, tracked with the deck's velocity fed forward
    // off the pad: back off (setpoint() holds the setpoint at off_pad_clearance_m meanwhile; back
    // over the pad the back-off goes on from its own height reference, min_deck_clearance_m)
    if (off_pad_) back_off(BackoffReason::OffPad);
    Scalar h_rate = Scalar(0);
    const Scalar backoff_height = std::max(p_.min_deck_clearance_m, p_.hold_height_m);
    Scalar h_ceiling = std::numeric_limits<Scalar>::infinity();
    // back off (phase 3): off-centre at any phase; before the final descent also on a coasting pad (the
    // pad followed on its prediction, below) or on an unhealthy heave filter (the deck followed on its prediction)
    // (this tick's snapshot holds both: vision_age_s = t - t_last_vision_; height_measured = heave_ok_ &&
    // heave_.healthy(t), and heave_ok_ holds here)
    const bool vision_fresh = snap_.vision_age_s <= p_.fsm.vision_stale_s;
    const bool heave_measured = snap_.height_measured;
    if (comp_phase_ != 3 && have_meas_ && e_xy_.norm() > p_.fsm.compensation_lost_radius_m)
      back_off(BackoffReason::OffCentre);
    const bool heave_backoff = heave_unhealthy_s_ > p_.heave_backoff_after_s;
    // the approach and the hold also back off on a pad that is only predicted (no frame for
    // max_pad_extrapolation_s: the coast), and a back-off approaches again only on a tracked one. Low over
    // the deck a pad swaying out of the camera's view (+-0.27 x +-0.20 m at the hold height) is not followed
    // closely enough to be found again, and the deck rose into the vehicle beside it: most of the missed
    // pads at sea state 4 (backing off at vision_stale_s instead: 13 unsafe against 6 in 4,800 landings)
    const bool pad_tracked =
        snap_.vision_age_s <= std::min(double(p_.max_pad_extrapolation_s), p_.fsm.vision_stale_s);
    if ((comp_phase_ == 0 || comp_phase_ == 1) && (!pad_tracked || heave_backoff))
      back_off(!pad_tracked ? BackoffReason::PadCoasting : BackoffReason::HeaveUnhealthy);
    // the final descent, too, backs off on a pad only predicted while the gear is still high enough
    // for the camera to see a tag (Params::final_descent_coast_min_height_m)
    if (in_final_descent && !pad_tracked && height_ > p_.final_descent_coast_min_height_m)
      back_off(BackoffReason::PadCoasting);
    // in the final descent stale vision backs off too: a gear that has not met the deck by then is
    // hovering over a height estimate carried through the range sensor's blind zone, and over a pad
    // position that is only predicted (the reason whatever else set phase 3 this tick)
    if (in_final_descent && !vision_fresh) {
      comp_phase_ = 3;
      why = BackoffReason::VisionStale;
    }
    // and so does a range sensor silent above its dead zone: for final_descent_range_timeout_s neither
    // a reading fused nor one in the dead zone (the sensor's floor value: the gear is in the last
    // decimetre). Timed from the later of the two, so a rejected spike among dead-zone readings does not
    // back off at once, and one floor-value spike buys no more than the timeout
    if (in_final_descent && !range_heard(t)) back_off(BackoffReason::RangeLost);
    // blind (no height measurement of any kind for blind_hold_after_s) in the approach or the hold:
    // pause there, holding the world height and climbing at blind_climb_mps (below), until the next
    // accepted measurement
    const bool unmeasured = !(t - heave_.last_accepted_time() <= p_.blind_hold_after_s);
    const bool blind = (comp_phase_ == 0 || comp_phase_ == 1) && unmeasured;
    tel_.blind_hold = blind;
    // the deck's height at the latest accepted measurement (the heave filter's, not the wave model's fill)
    if (heave_.last_accepted_time() != t_deck_measured_) {
      t_deck_measured_ = heave_.last_accepted_time();
      deck_z_measured_ = z_sensor_ + heave_now_.d_m();
    }
    if (!blind) switch (comp_phase_) {  // blind: h_ref_ stays, no final descent starts
      case 0:  // approach at the compensation descent speed down to the hold height
        h_rate = -p_.compensation_descent_mps;
        if (h_ref_ + h_rate * dt <= p_.hold_height_m) {
          h_ref_ = p_.hold_height_m;
          h_rate = Scalar(0);
          comp_phase_ = 1;
          t_hold_start_ = t;
        }
        break;
      case 1:  // hold: wait for a quiet moment of the predicted heave, centred
        // the final descent only on a recent frame: the pad's sway makes a coasting prediction wrong
        // by decimetres within a second (sea state 3); and on a range sensor heard lately, or the
        // rule above backs it off on its first tick
        if (have_meas_ && e_xy_.norm() <= p_.fsm.compensation_radius_m &&
            snap_.vision_age_s <= p_.final_descent_max_vision_age_s && range_heard(t) && touchdown_window_open(t)) {
          comp_phase_ = 2;
          t_final_deadline_ = t + final_descent_duration_s() + p_.final_descent_overrun_s;
        }
        break;
      case 3:  // back off: climb while re-centring, then approach again
        h_rate = h_ref_ < backoff_height ? p_.backoff_climb_mps : Scalar(0);
        h_ceiling = std::max(h_ref_, backoff_height);
        if (pad_tracked && heave_measured && have_meas_ && e_xy_.norm() <= p_.fsm.compensation_radius_m)
          comp_phase_ = 0;
        break;
      default:  // final descent through the blind zone, until contact
        h_rate = -p_.touchdown_speed_mps;
        // back to the hold height, to wait for the next crest: drifting off the pad before the gear is
        // down; or not down final_descent_overrun_s after the planned end over a deck falling away (it
        // passed its crest and the descent chases it: Params::final_descent_overrun_s)
        {
          const bool drifting =
              h_ref_ > Scalar(0.05) && have_meas_ && e_xy_.norm() > Scalar(2) * p_.fsm.compensation_radius_m;
          const bool overrun = t > t_final_deadline_ && deck_vz_ > p_.final_descent_overrun_min_fall_mps;
          if (drifting || overrun) {
            comp_phase_ = 0;
            t_hold_start_ = t;
          }
        }
        break;
    }
    // The reference may go 0.2 m below the deck, or 0.2 m below the estimated height when that is
    // lower: a gear that has not met the deck is above it, so an estimate under zero is wrong by at
    // least that much (the blind zone, vision lost at close range) and a fixed floor left the vehicle
    // hovering centimetres over the deck while the pad drifted out from under it (sea state 3, no
    // faults: the campaign's seed 96 at 0.35 m/s drift, a missed pad).
    const Scalar h_floor = std::isfinite(height_) ? std::min(Scalar(-0.2), height_ - Scalar(0.2)) : Scalar(-0.2);
    h_ref_ = std::clamp(h_ref_ + h_rate * dt, h_floor, std::max(h_floor, h_ceiling));
    // in the final descent the reference leads the estimated height by at most final_descent_max_lead_m
    if (comp_phase_ == 2 && p_.final_descent_max_lead_m > Scalar(0) && std::isfinite(height_))
      h_ref_ = std::max(h_ref_, height_ - p_.final_descent_max_lead_m);
    vff.z() = deck_vz_ - h_rate;  // NED: a falling height reference is a downward velocity
    aff.z() = deck_accel_z(t);
    // Backing off or blind, the setpoint climbs or holds its world height, never descends: it follows
    // a rising deck up, but not a deck estimate falling away (the range sensor past the deck's edge),
    // nor one dragged down by the vehicle's own descent (a filter that lost its range sensor
    // explains the vehicle's motion as the deck's: a setpoint on it runs away into the deck).
    const bool hold_world = comp_phase_ == 3 || blind;
    if (hold_world && !world_hold_) {
      world_hold_ = true;
      z_hold_ = last_sp_.valid ? last_sp_.position_ned.z() : p.z();  // from where the vehicle was sent
    } else if (!hold_world && world_hold_) {
      world_hold_ = false;
      // go on from where it is (a hold that climbed stays a hold: its final descent, timed on its
      // duration from h_ref_, may start from up there; sending it back to the approach instead did
      // no better, 21 unsafe against 17 over 9,600 landings at sea states 3-4)
      h_ref_ = std::max(h_ref_, deck_z_ - z_hold_ - p_.gear_bottom_z_body_m);
    }
    const Scalar z = deck_z_ - h_ref_ - p_.gear_bottom_z_body_m;
    if (!world_hold_) return z;
    if (z < z_hold_ || !std::isfinite(z_hold_)) {
      z_hold_ = z;
    } else {
      vff.z() = std::min(vff.z(), Scalar(0));
      aff.z() = Scalar(0);
      tel_.deck_accel_predicted = false;
    }
    // Unmeasured (blind, or backing off blind), the setpoint also climbs in the world frame, up to
    // the back-off height over the deck where it was last measured: a deck that turns upward while
    // nothing measures it (the sonar's incidence dropouts over a pitching deck, no tag in view that
    // close) meets a vehicle climbing away from it instead of one holding still.
    if (unmeasured && p_.blind_climb_mps > Scalar(0) && std::isfinite(deck_z_measured_)) {
      const Scalar z_top = deck_z_measured_ - backoff_height - p_.gear_bottom_z_body_m;
      if (z_hold_ > z_top) {
        z_hold_ = std::max(z_hold_ - p_.blind_climb_mps * dt, z_top);
        vff.z() = std::min(vff.z(), -p_.blind_climb_mps);
        aff.z() = Scalar(0);
        tel_.deck_accel_predicted = false;
      }
    }
    return z_hold_;
  }

  // Has the range sensor been heard within final_descent_range_timeout_s: a reading fused, or one in
  // its dead zone (its floor value: the gear in the last decimetre), whichever is later? True with the
  // timeout infinite (off), false with neither ever heard.
  [[nodiscard]] bool range_heard(TimeS t) const noexcept {
    if (!std::isfinite(p_.final_descent_range_timeout_s)) return true;
    const TimeS fused = heave_.last_range_time();
    TimeS heard = std::isnan(fused) ? t_dead_zone_ : fused;
    if (t_dead_zone_ > heard) heard = t_dead_zone_;  // false while t_dead_zone_ is NaN
    return t - heard <= double(p_.final_descent_range_timeout_s);  // false while heard is NaN
  }

  // The deck's vertical acceleration (NED) to feed forward: the deck acceleration predictor's when
  // it is on (Params::deck_accel_prediction), healthy and answers; else the heave filter's Singer state.
  Scalar deck_accel_z(TimeS t) noexcept {
    Scalar a = Scalar(0);
    if (p_.deck_accel_prediction && deck_acc_.predict(t, a) == Status::Ok) {
      tel_.deck_accel_predicted = true;
      return a;
    }
    return heave_now_.a_deck_z_mps2();
  }

  // s, the final descent's planned duration from the reference now: down to 2 cm under the deck
  [[nodiscard]] Scalar final_descent_duration_s() const noexcept {
    return (h_ref_ + Scalar(0.02)) / p_.touchdown_speed_mps;
  }

  // Time the contact at a crest of the heave: the deck's highest point, where
  // its vertical speed passes through zero and it starts to fall away (a
  // vehicle lagging its motion then meets it softer, not harder as at a
  // trough). The final descent of duration T starts when a crest is
  // predicted T from now: from the AR deck predictor when it is healthy,
  // else from the heave filter's deck velocity and acceleration (a local
  // parabola). After max_touchdown_wait_s it descends anyway.
  bool touchdown_window_open(TimeS t) const noexcept {
    if (t - t_hold_start_ >= p_.max_touchdown_wait_s) return true;
    if (!p_.deck_prediction) return t - t_hold_start_ >= p_.untimed_hold_s;
    const Scalar duration = final_descent_duration_s();
    const Scalar tol = p_.touchdown_timing_tol_s;
    if (deck_.healthy()) {
      // the first predicted crest: the predicted deck velocity (NED down) turns from < 0 (rising) to >= 0;
      // looked for no farther than the predictor reaches (past max_horizon_s it holds its last value), so
      // the loop is bounded whatever touchdown_speed_mps makes of the duration
      Scalar z, vz_prev = Scalar(0);
      bool have_prev = false;
      const Scalar reach = std::min(duration + Scalar(1.0), Scalar(p_.deck_predictor.max_horizon_s));
      for (Scalar a = Scalar(0); a <= reach; a += Scalar(0.05)) {
        Scalar vz;
        if (deck_.predict(t + a, z, vz) != Status::Ok) break;
        if (have_prev && vz_prev < Scalar(0) && vz >= Scalar(0)) {
          return std::abs(a - duration) <= tol && std::abs(deck_vz_) <= p_.quiet_deck_speed_mps;
        }
        vz_prev = vz;
        have_prev = true;
      }
      return false;
    }
    // local parabola: rising (v < 0) and decelerating (a > 0), crest in -v / a
    const Scalar v = deck_vz_, acc = heave_now_.a_deck_z_mps2();
    if (!(v < Scalar(0) && acc > p_.crest_min_decel_mps2)) return false;
    return std::abs(-v / acc - duration) <= tol;
  }

  Setpoint<Scalar> hold_current(Setpoint<Scalar> sp) const noexcept {
    if (!history_.empty()) {
      sp.valid = true;
      sp.position_ned = history_.newest().p_world_m;
      sp.velocity_ff_ned.setConstant(kNaN);
      sp.motors_off = false;
    }
    return sp;
  }

  // ------------------------------------------------------------ members
  Params p_;
  ParamsError error_{};
  Status config_status_ = Status::Ok;
  Fusion fusion_;
  VehicleHistory<Scalar> history_;
  PadTracker<Scalar> pad_;
  PadTracker<Scalar> pad_ff_;  ///< the acceleration fed forward (Params::feedforward_accel_sd_mps2)
  TimeS t_ff_start_ = 0;       ///< exposure of pad_ff_'s first measurement since its (re)start
  HeaveFilter<Scalar> heave_;
  HeaveFilter<Scalar> heave_now_;
  DeckPredictor<Scalar> deck_;
  DeckAccelPredictor<Scalar> deck_acc_;
  SwayModels sway_;         ///< the pad's NED x and y about its moving mean (Params::sway_prediction)
  SwayModels sway_before_;  ///< sway_ as it was before its last feed (feed_sway, take_back_sway)
  PiTracker<Scalar> pi_;
  HeaveCompensator<Scalar> comp_;
  CircleSearch<Scalar> search_;
  SlantedDescent<Scalar> slanted_;
  AltitudeStepper<Scalar> stepper_;
  fsm::Machine<LandingState> machine_{LandingState::Rendezvous};
  Events events_;
  LandingSnapshot snap_;
  LandingTelemetry<Scalar> tel_;
  FusionResultT last_fusion_;
  State now_;
  PadInWorld<Scalar> meas_;
  State meas_vehicle_;
  Vec3<Scalar> vessel_fix_ = Vec3<Scalar>::Zero();
  Vec2<Scalar> pad_xy_ = Vec2<Scalar>::Zero(), pad_v_ = Vec2<Scalar>::Zero(), pad_a_ = Vec2<Scalar>::Zero();
  Vec2<Scalar> e_xy_ = Vec2<Scalar>::Zero();
  Vec2<Scalar> pad_v_mean_ = Vec2<Scalar>::Zero();  ///< the track's velocity low-passed (Params::pad_mean_velocity_tau_s)
  bool v_mean_ok_ = false;
  TimeS t_v_mean_ = std::numeric_limits<double>::quiet_NaN(), t_v_mean0_ = 0;
  Vec2<Scalar> hold_xy_ = Vec2<Scalar>::Zero();
  Vec2<Scalar> search_fix0_ = Vec2<Scalar>::Zero();  ///< the vessel fix the search follows the vessel from
  bool search_fix0_ok_ = false;                       ///< search_fix0_ is a fix (else none had come yet)
  Setpoint<Scalar> last_sp_;
  TimeS t_last_step_ = 0, t_state_entry_ = 0, t_last_vision_ = 0, t_last_frame_ = 0, t_vessel_fix_ = 0;
  TimeS t_final_deadline_ = std::numeric_limits<double>::infinity();  ///< phase 2 ends here if not down
  TimeS t_contact_since_ = 0, t_contact_msg_ = 0, t_hold_start_ = 0, t_snap_ = std::numeric_limits<double>::quiet_NaN();
  TimeS t_centred_frame_ = std::numeric_limits<double>::quiet_NaN();
  TimeS t_dead_zone_ = std::numeric_limits<double>::quiet_NaN();  ///< newest range reading in the dead zone
  Scalar slant_distance_ = 0, heave_unhealthy_s_ = 0, off_centre_s_ = 0;
  bool off_pad_ = false;     // off the pad below off_pad_clearance_m (update_off_pad)
  Scalar z_off_pad_ = std::numeric_limits<Scalar>::infinity();  // its NED z setpoint so far (climbs or holds)
  bool world_hold_ = false;  // Compensation climbs or holds its NED z setpoint z_hold_ (see compensation_z)
  Scalar z_hold_ = 0;
  Scalar deck_z_measured_ = kNaN;  // NED z of the deck after the latest accepted height measurement (Compensation)
  TimeS t_deck_measured_ = kNaN;   // that measurement's time (heave_.last_accepted_time())
  Scalar pad_yaw_ = 0, yaw_hold_ = 0, yaw_sp_ = 0, z_ref_ = 0, h_ref_ = 0, time_placed_ = 0;
  Scalar z_sensor_ = 0, deck_z_ = 0, rel_vz_ = 0, deck_vz_ = 0, height_ = 0, placement_error_ = 0;
  Scalar floor_vz_ = std::numeric_limits<Scalar>::quiet_NaN();  ///< m/s NED, the vehicle's when the dead-zone floor first held
  int dead_zone_run_ = 0;  ///< consecutive range readings in the dead zone
  int frames_seen_ = 0, frames_missed_ = 0, frames_centred_ = 0, retries_ = 0, tags_used_ = 0, comp_phase_ = 0;
  BackoffReason backoff_reason_ = BackoffReason::None;
  bool seen_in_state_ = false, placed_ = false, have_vessel_fix_ = false, have_meas_ = false, contact_ = false;
  bool yaw_initialised_ = false, heave_ok_ = false, search_exhausted_ = false, at_search_height_ = false;
};

}  // namespace deckland
