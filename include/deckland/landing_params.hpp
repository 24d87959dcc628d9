// deckland/landing_params.hpp — every tunable of the landing, in one struct.
//
// `LandingParams` gathers the mounting of the sensors, the camera, and the
// Params of every component (fusion, pad tracker, heave filter, deck
// predictor, control laws, state machine) plus the controller's own
// heights, speeds and switches. Every field has its unit and default in its
// doc comment; defaults come from the paper where it gives them (camera
// 20 fps, range 30 Hz trusted under 0.75 m, vision stale after 1 s, search
// radius step 0.5 m, altitude steps 0.1 m). `validate()` names the first bad
// field as "group.field".
//
// Two presets: the defaults are deckland's full method; `paper()` is the
// method exactly as published (PaperLinear fusion, the basic constant-
// velocity heave filter on the ultrasonic alone, the PI and compensation
// laws without feed-forward, no latency compensation, motors cut at the
// Landing threshold).
//
// Frames: body FRD, camera optical, NED world (core/frames.hpp). Heights are
// of the bottom of the landing gear above the pad surface (m, up positive).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>

#include "deckland/control/altitude_steps.hpp"
#include "deckland/control/circle_search.hpp"
#include "deckland/control/heave_compensation.hpp"
#include "deckland/control/pi_tracker.hpp"
#include "deckland/control/placement.hpp"
#include "deckland/control/slanted_descent.hpp"
#include "deckland/core/frames.hpp"
#include "deckland/core/types.hpp"
#include "deckland/estimation/deck_accel_predictor.hpp"
#include "deckland/estimation/deck_predictor.hpp"
#include "deckland/estimation/heave_filter.hpp"
#include "deckland/estimation/pad_tracker.hpp"
#include "deckland/fsm/landing_fsm.hpp"
#include "deckland/vision/camera_model.hpp"
#include "deckland/vision/pose_fusion.hpp"

namespace deckland {

/// How the vehicle's yaw is commanded during the landing.
enum class YawMode : std::uint8_t {
  Constant,         ///< the paper: the yaw at start is kept for the whole landing
  AlignWithVessel,  ///< Tracking and Compensation turn to the vessel heading + yaw_offset_rad, rate-limited
};

/// Which bad field validate() found: "group.field" (group empty for the controller's own fields).
struct ParamsError {
  const char* group = nullptr;
  const char* field = nullptr;
  [[nodiscard]] bool ok() const noexcept { return field == nullptr; }
  /// Writes "group.field" (or "field") into buf; returns buf.
  const char* format(char* buf, std::size_t n) const noexcept {
    if (n == 0) return buf;
    if (field == nullptr) {
      std::snprintf(buf, n, "ok");
    } else if (group == nullptr || group[0] == '\0') {
      std::snprintf(buf, n, "%s", field);
    } else {
      std::snprintf(buf, n, "%s.%s", group, field);
    }
    return buf;
  }
};

template <typename Scalar_ = double>
struct LandingParams {
  using Scalar = Scalar_;

  // ---------------------------------------------------------------- mounting
  /// Camera pose in the body frame (default: on the belly, 5 cm below the
  /// body origin, looking straight down with the top of the image forward).
  Transform3<Scalar> body_T_camera =
      make_transform<Scalar>(body_R_camera_down<Scalar>(), Vec3<Scalar>(Scalar(0), Scalar(0), Scalar(0.05)));
  /// Ultrasonic position in the body frame, m (looks along body +z).
  Vec3<Scalar> body_t_range_sensor = Vec3<Scalar>(Scalar(0), Scalar(0), Scalar(0.05));
  /// Bottom of the landing gear in the body frame (z, m): 0.10 m below the
  /// camera and the ultrasonic (DESIGN.md).
  Scalar gear_bottom_z_body_m = Scalar(0.15);
  PinholeCamera<Scalar> camera{};  ///< 640x480, fx = fy = 530 (Raspicam v2)

  // ---------------------------------------------------------------- components
  /// The fusion's defaults but for Joint's direct path (joint_direct_seed), which the controller
  /// keeps off: with every fault of `deckland-campaign --faults all` on (sea state 3, 2,500
  /// landings, --seed-base 1, 1001, 2001, 3001, 4001) it landed 86.6 % against 87.8 % and
  /// ended 165 landings unsafely (hard, off the pad, roll-bar) against 137, while without
  /// faults it was even. Not understood yet; until it is, every frame goes through the
  /// consensus of the planar poses.
  FusionParams<Scalar> fusion = default_fusion();
  PadTrackerParams<Scalar> pad_tracker = default_pad_tracker();
  HeaveFilterParams<Scalar> heave = default_heave();
  DeckPredictorParams<Scalar> deck_predictor{};
  DeckAccelPredictorParams<Scalar> deck_accel_predictor{};
  PiTrackerParams<Scalar> pi = default_pi();
  HeaveCompensationParams<Scalar> compensation{};
  PlacementParams<Scalar> placement = default_placement();
  CircleSearchParams<Scalar> search = default_search();
  /// Its end height is fsm.tracking_height_m (the controller sets it).
  SlantedDescentParams<Scalar> slanted{};
  /// Its limits are fsm.tracking_height_m and fsm.search_height_m (the
  /// controller sets them); one 0.1 m step per 0.2 s = 0.5 m/s by default.
  AltitudeStepParams<Scalar> steps = default_steps();
  FsmParams fsm = default_fsm();

  // ---------------------------------------------------------------- method switches
  bool latency_compensation = true;   ///< place each image with the vehicle state at its exposure time
  bool velocity_feedforward = true;   ///< feed the pad's estimated velocity (and the deck's) forward
  bool deck_prediction = true;        ///< time the touchdown on the predicted heave (deck_predictor)
  /// With deck_prediction: while the heave filter is not healthy (no range reading accepted within
  /// heave.healthy_range_age_s; vision distances may still be fused into it, above the range
  /// sensor's reach), the deck's height and speed come from the deck predictor once it is healthy,
  /// not from the filter, whose deck model knows nothing of the waves.
  bool predictor_fills_range_gaps = true;
  /// In Compensation, the deck's vertical acceleration fed forward comes from the deck acceleration
  /// predictor (deck_accel_predictor, a linear predictor learnt online) once it is healthy and while
  /// it answers (through the range sensor's blind zone up to its horizon past the last reading),
  /// instead of the heave filter's Singer state. Off by default: on the campaign grid (README) it
  /// lowered the touchdown speed p95 at sea state 2 (0.56-0.59 to 0.48-0.57 m/s) but at sea state 4
  /// it brought 8 hard contacts and 4 missed pads in 1,200 landings against 2 and 1.
  bool deck_accel_prediction = false;
  /// With latency_compensation and velocity_feedforward: a pad lost from view for longer than
  /// max_pad_extrapolation_s is followed on a wave model of its horizontal motion (two AR predictors
  /// with deck_predictor's settings, on the track's position about its mean-velocity drift) once they
  /// are healthy, instead of on the mean velocity alone: the pad sways and surges by decimetres within
  /// a second in sea state 3-4, and a vehicle held over its mean position meets the deck off the pad.
  bool sway_prediction = true;
  /// s: a coasting pad position moves from the track's extrapolation to the sway prediction over this long.
  Scalar sway_blend_s = Scalar(0.4);
  /// s: a coasting pad lets the track's last velocity about its mean drift decay over this time
  /// constant, so that the velocity fed forward has no step where the coast starts (test
  /// WhereTheCoastStartsTheVelocityFedForwardHasNoStep).
  Scalar coast_decay_s = Scalar(0.4);
  /// A predicted sway is held within this many of the sway's own sds (plus 5 cm) of its mean.
  Scalar sway_max_sd = Scalar(3.0);
  /// m and s: a track update more than sway_gate_m from the sway models' own prediction of it, at
  /// most sway_gate_max_gap_s after the previous update, is kept out of their history (no sea moves
  /// a pad 0.3 m in a frame or two), at most sway_max_skips in a row. sway_gate_m infinite: off.
  Scalar sway_gate_m = Scalar(0.3);
  TimeS sway_gate_max_gap_s = 0.3;
  int sway_max_skips = 3;
  bool gate_pad_measurements = true;  ///< reject pad positions inconsistent with the track (false detections)
  bool use_vehicle_acceleration = true;  ///< feed the autopilot's vertical acceleration to the heave filter
  /// Move the search circles with the vessel's GNSS fix (a drifting vessel
  /// leaves a fixed circle behind: 0.21 m/s is 50 m in 4 minutes).
  bool search_follows_vessel = true;
  /// Cut the motors only on contact (the host's land detector) or at
  /// touchdown_height; false = the paper's Landing: cut at the Landing
  /// threshold and free-fall the rest.
  bool controlled_touchdown = true;

  /// NED down (m) of the deck surface before vision or the ultrasonic has
  /// measured it, e.g. the local-position origin of a vehicle that took off
  /// from this deck (PX4's z = 0 at home). NaN: use the vessel GNSS fix's
  /// down (metres of error: the search may then fly too high or too low).
  Scalar deck_z_hint_m = std::numeric_limits<Scalar>::quiet_NaN();

  // ---------------------------------------------------------------- heights (gear above pad), m
  Scalar rendezvous_height_m = Scalar(8);   ///< above the vessel's GNSS height during Rendezvous
  Scalar start_height_m = Scalar(6);        ///< Initialization looks for the pad from this height
  Scalar abort_height_m = Scalar(5);        ///< Aborted holds this height above the last known pad
  Scalar landing_drop_m = Scalar(20);       ///< Landing: the altitude reference this far below (paper: 20 m)

  // ---------------------------------------------------------------- compensation (deckland)
  /// Relative descent speed in Compensation above hold_height_m, m/s (the
  /// paper's v_{r,z}^des of Eq. 5; NED: positive = closing).
  Scalar compensation_descent_mps = Scalar(0.35);
  /// Gear height held over the heaving deck while the touchdown is timed, m.
  Scalar hold_height_m = Scalar(0.30);
  /// Relative speed of the final descent through the sensor's blind zone, m/s.
  Scalar touchdown_speed_mps = Scalar(0.2);
  /// m/s: the final descent starts at a predicted crest (touchdown_timing_tol_s) only while the
  /// deck's vertical speed now is at most this (NED, either sign); a deck moving faster is not near a
  /// quiet moment whatever the prediction says. Used with the AR deck predictor (deck_prediction).
  Scalar quiet_deck_speed_mps = Scalar(0.5);
  /// s: the final descent starts when the deck's next crest (its vertical speed turning from rising
  /// to falling) is predicted within this of the moment the descent would reach the deck.
  Scalar touchdown_timing_tol_s = Scalar(0.1);
  /// m/s^2: with the AR deck predictor unhealthy, the crest is the heave filter's local parabola, and
  /// only a deck decelerating at more than this has one.
  Scalar crest_min_decel_mps2 = Scalar(0.05);
  /// s: without deck prediction (the paper), the hold lasts this long before the final descent.
  Scalar untimed_hold_s = Scalar(1);
  /// Longest wait for a quiet moment before descending anyway, s.
  Scalar max_touchdown_wait_s = Scalar(8);
  /// s: a final descent that has not met the deck this long after its planned end (its height
  /// reference down to 2 cm under the deck at touchdown_speed_mps), over a deck falling at more than
  /// final_descent_overrun_min_fall_mps, goes back to the hold height and waits for the next crest.
  /// The deck has passed its crest, and the vehicle chases it down: in the missed pads of sea state 4
  /// the gear met the deck 1.3-2.1 s after the crest, the camera's last tag 0.4-0.8 s before contact,
  /// while the pad swayed 0.4-0.5 m out from under it. Over a still deck it never fires, so an
  /// autopilot that lags the descent still lands. Infinity: off.
  Scalar final_descent_overrun_s = Scalar(0.6);
  /// m/s (NED, down): how fast the deck must be falling for final_descent_overrun_s to end a descent.
  Scalar final_descent_overrun_min_fall_mps = Scalar(0.1);
  /// m: outside Compensation and Landing the setpoint never puts the gear
  /// lower than this above the deck as it is now (heave filter), and follows
  /// a rising deck with its velocity fed forward; Ascending (a retry) thus
  /// climbs to it at once before the paper's 0.1 m steps. Retries start low
  /// (0.3-1.4 m) over a deck that rises at up to ~1 m/s in sea state 3,
  /// faster than the steps climb (0.5 m/s), and Tracking after a retry held a
  /// world height: in the all-faults campaign 24 of 32 hard or off-pad
  /// contacts were the deck catching a vehicle in Ascending. Below
  /// fsm.compensation_height_m, so that Compensation can start. 0: off (the paper).
  Scalar min_deck_clearance_m = Scalar(1.0);
  /// m/s: drifting off-centre in Compensation (beyond fsm.compensation_lost_radius_m), at any
  /// phase, the height reference climbs at this rate to min_deck_clearance_m (no higher than it
  /// was, if it was higher) while the vehicle re-centres, then the approach starts again. Until
  /// fsm.off_centre_timeout_s it is not a retry: the pad is in view. A retry for every such
  /// excursion (the paper-like 0.5 s) left 5.4 % of the all-faults landings without retries.
  Scalar backoff_climb_mps = Scalar(1.0);
  /// m: below this gear height over the deck the vehicle keeps within off_pad_radius_m of the pad
  /// centre. The pad is the one part of a deck known to be clear; around it stand the fittings of a
  /// small vessel (the reference catamaran's roll-bar, 1.2 m high, 1.95 m aft of the pad centre;
  /// masts, rails, antennas), and a gust that blows the vehicle off the pad at the tracking or hold
  /// height blows it into them. When the vehicle is (or within off_pad_lookahead_s, at its velocity
  /// relative to the pad's, will be) farther than off_pad_radius_m from the pad centre, in Tracking,
  /// Hovering, Descending, Ascending or Compensation with a pad estimate, the setpoint climbs at once
  /// to this height over the deck as it is now, following a rising deck up, until the vehicle is
  /// back within half the radius. Compensation backs off meanwhile (the climb then holds its world
  /// height over a falling deck, as the back-off does) and goes on from min_deck_clearance_m once
  /// back over the pad; the altitude steps of Ascending and Descending go on from this height. In
  /// the all-faults campaign the gusts (4-10 m/s, their 1 - cos rise in 0.25-1.5 s) push a PX4-like
  /// position loop 1.5-2 m off its setpoint: 6 of 5,000 landings met the roll-bar without this rule.
  /// It relies on the pad estimate: a vehicle that believes itself over the pad is not protected.
  /// 0: off (the paper).
  Scalar off_pad_clearance_m = Scalar(2.0);
  /// m, horizontal distance from the pad centre beyond which off_pad_clearance_m applies (the
  /// reference pad's half-diagonal is 0.71 m).
  Scalar off_pad_radius_m = Scalar(0.8);
  /// s, the horizontal distance is also predicted this far ahead at the velocity relative to the
  /// pad's (the larger of the two counts), so that the climb starts before the vehicle leaves the
  /// pad: at 1.5 m/s, 0.75 m earlier. A vehicle lagging a swaying pad triggers it too, now and then;
  /// the climb then costs a few seconds. (All-faults campaign, 5,000 landings: with 0 s one roll-bar
  /// hit and one missed pad were left, with 0.25 s and 0.5 s none.)
  Scalar off_pad_lookahead_s = Scalar(0.5);
  /// s: no pad frame for this long counts as off the pad too (until a frame puts the vehicle back
  /// within half of off_pad_radius_m). The pad's position is then a prediction, and at sea state 4
  /// the deck surges 1.5 m in 1.4 s: the two roll-bar hits and most missed pads of 2,400 sea-state-4
  /// landings were a vehicle held over a predicted pad that had moved away (unsafe 19 -> 9 with this
  /// at 1 s; the all-faults campaign, whose dropouts last 0.5-3 s, within its noise: 5 and 7
  /// unsafe of 5,000 without and with it).
  /// Infinity: off.
  Scalar off_pad_vision_age_s = Scalar(1.0);
  /// s: the heave filter unhealthy this long in Compensation, before the final descent, backs off
  /// too (on vision it backs off in the approach and hold once the pad coasts, max_pad_extrapolation_s,
  /// and in the final descent once vision is stale, fsm.vision_stale_s). Shorter gaps
  /// between accepted range readings are common over a tilting deck and are ridden through.
  /// 0.25 s: in the all-faults campaign (5,000 landings) 0.5 s let 19 landings end unsafely, 0.25 s 11
  /// (the deck at sea state 3 turns from falling to rising at 1 m/s within half a second).
  Scalar heave_backoff_after_s = Scalar(0.25);
  /// s: in the final descent, for this long no range reading fused and none in the dead zone (a silent
  /// sensor, or every reading refused) backs off (BackoffReason::RangeLost). The final descent does not
  /// back off on an unhealthy heave filter: the dead zone blinds the sensor in its last decimetre, and
  /// the filter is unhealthy there by design. But above the dead zone a silent sensor (a spike or dropout
  /// burst, every reading refused) leaves the filter dead-reckoning a deck that can turn within 0.3 s at
  /// sea state 3, while the setpoint follows its estimate down. In the all-faults campaign (10,000
  /// landings) the hard contacts left were of this kind, 0.3-0.6 s without a fused reading: unsafe 11 -> 6;
  /// sea states 3-4 on seeds 1-1600 (19,200): unsafe 14 -> 11, aborted 0 -> 0. 0.15 s is 4-5 readings at
  /// 30 Hz; a spike and the jump after it cost two. Timed from the later of the last fused reading and
  /// the last dead-zone one (timed from the fused one alone, a refused spike among dead-zone readings
  /// backed off next to the deck: 2 aborts in those 19,200). The hold starts no final descent while the
  /// sensor has not been heard within it either (it would back off on its first tick). Infinity: off.
  Scalar final_descent_range_timeout_s = Scalar(0.15);
  /// m: in the final descent the height reference is kept at most this far below the estimated height,
  /// so the autopilot's position loop (MPC_Z_P, 1/s) closes at most about this many m/s faster than the
  /// reference descends. Without it, a vehicle held back while the reference ran on (a deck falling
  /// away faster than it could follow, the heave filter dropped in the dead zone) found its setpoint up
  /// to 0.5 m below it, and dived at 1.4 m/s into a deck that had turned (sea state 3, seed 688 of the
  /// seeds campaign: 1.14 m/s at contact). On sea states 3-4, seeds 1-1600 (19,200 landings), unsafe
  /// 11 -> 11 (688 lands; one landing 0.51 m off the centre before, 0.53 now, is a missed pad); all
  /// faults, 10,000 landings: the same 6 unsafe. 0: no limit.
  Scalar final_descent_max_lead_m = Scalar(0.2);
  /// s: in the final descent, while the deck predictor fills a range gap (predictor_fills_range_gaps),
  /// a range reading in the sensor's dead zone heard within this long bounds the deck: the gear is on
  /// it or above it, so a predicted deck above the gear (height below 0) is put at the gear (height 0),
  /// falling at least as fast as the vehicle was when the prediction first crossed the gear in this
  /// descent (latched: the vehicle's speed of each tick follows the deck speed fed forward, and the two
  /// would run away together). Without it, the predictor's deck (its speed a finite difference of 0.1-s
  /// samples: 0.17 m/s against a true 1.0 m/s at sea state 4, seed 1375) rose 0.04-0.16 m above the
  /// gear at the handover from the filter, and the vehicle hovered 0.05-0.15 m over a falling deck for
  /// 0.5-1 s while the pad swayed out from under it (missed pads). Sea states 3-4, seeds 1-1600 (19,200
  /// landings): unsafe 11 -> 10 (two missed pads land; 949 meets the deck 0.535 m off centre), every cell
  /// >= 99.5 %; all faults (10,000): 7 -> 6; no abort either way. Telemetry dead_zone_floor.
  /// The same reading bounds the deck from below: a predicted deck farther under the sensor than its
  /// dead zone (heave.range_dead_zone_m; 0.1 m under the gear with the default mounting) is moved up
  /// to the dead zone's edge, its speed kept (telemetry dead_zone_ceiling). Without it a deck that rose
  /// from its prediction was estimated up to 0.35 m under a gear 1-6 cm over it, and the setpoint
  /// pressed the gear onto it while the pad slid out from under it (all faults, seed 11058: touchdown
  /// 0.57 m off the centre). All faults (10,000): 6 -> 5
  /// unsafe (11058 lands); sea states 3-4 (19,200): the same 10 unsafe, sea state 4 offset p95 0.270 ->
  /// 0.268 m; no abort either way. 0: off (both).
  Scalar dead_zone_floor_age_s = Scalar(0.15);
  /// s: in Compensation's approach and hold, no height measurement of any kind (a range reading or a
  /// vision distance) accepted by the heave filter for this long pauses the approach: the height
  /// reference stops where it is and the setpoint holds its world height (it follows a rising deck
  /// up, never a deck estimate down). The filter is then dead-reckoning the deck on its model and
  /// explains the vehicle's own descent as the deck's: a setpoint on it runs into a deck that turned.
  /// The approach goes on with the first accepted measurement (no back-off, no retry). A 30 Hz range
  /// sensor leaves 33 ms between readings: 0.1 s is three readings missed or rejected. Infinity: off.
  Scalar blind_hold_after_s = Scalar(0.1);
  /// m/s: while nothing measures the height in Compensation's approach, hold or back-off (no
  /// measurement accepted for blind_hold_after_s; infinity there turns this off too), the setpoint
  /// also climbs in the world frame at this rate, up to the back-off height (max(min_deck_clearance_m,
  /// hold_height_m)) over the deck as the heave filter had it after its latest accepted measurement
  /// (the ceiling bounds the climb; following a rising deck estimate up may still go higher). Nothing
  /// climbs before the first measurement in Compensation. Measured again, the approach or hold goes
  /// on from the height it climbed to (a hold's final descent may start from there). At most 100.
  /// The range sensor goes quiet exactly when the vehicle tilts after a swaying pad over a pitching
  /// deck (incidence dropouts), and at the hold height no tag is in view: at sea states 3-4 the deck
  /// turned from falling to rising at 1-1.6 m/s inside such gaps of 0.3-0.7 s and met a vehicle
  /// holding its world height (most hard contacts of the grid, in the approach or the hold, not the
  /// final descent). Grid at sea states 3-4, seeds 1-800 (9,600 landings): unsafe 33 -> 17, hard
  /// contacts 23 -> 8; 1.0 m/s did as well (16) with more aborts (8 against 2). 0: hold only.
  Scalar blind_climb_mps = Scalar(0.5);
  /// s: Compensation starts its final descent only on a pad frame at most this old (its exposure);
  /// over a swaying deck a coasting pad prediction is decimetres off within a second.
  Scalar final_descent_max_vision_age_s = Scalar(0.4);
  /// m: the final descent backs off on a pad only predicted (no frame for max_pad_extrapolation_s, as
  /// the approach and the hold do) while the estimated gear height is above this. Up there the range
  /// sensor still measures and the camera should see a tag; the blind part of the descent (at least
  /// 0.75 s at touchdown_speed_mps) is still ahead, and over it a coasting pad drifts decimetres. Lower,
  /// the dead zone and the camera's close-range view blind both sensors anyway, and only stale vision
  /// (fsm.vision_stale_s) backs off. Traced from seed 3074 of the fault campaign: a vision dropout at
  /// 0.42 m, centred; 0.85 s of descent on the coasting pad; the deck met 0.54 m off centre. All
  /// faults (10,000): unsafe 5 -> 4 (3074 lands; no missed pad left); sea states 3-4 (19,200): the
  /// same 10 unsafe, 358 landings fly differently, retries 1,957 -> 2,004. +inf: off.
  Scalar final_descent_coast_min_height_m = Scalar(0.15);
  /// Vertical position gain the host's autopilot applies to the setpoint
  /// (PX4 MPC_Z_P), 1/s; used to encode a velocity as a position offset.
  Scalar autopilot_z_p = Scalar(1.0);
  /// 1: the D gain of the host autopilot's horizontal velocity loop on the vehicle's measured
  /// acceleration (PX4 MPC_XY_VEL_D_ACC, 0.2 by default). That loop sets acceleration = feed-forward +
  /// P e_v + I - D a_measured, so a vehicle that follows a fed-forward acceleration a exactly is short of
  /// it by D a, and the P and I terms make that up only by trailing (e_v = D a / P: 0.11 m/s per m/s^2
  /// with PX4's 1.8/s). With this set, the pad's horizontal acceleration is fed forward times (1 + this)
  /// (horizontal_accel_ff()). 0 (the default): as estimated. Measured against sim::Px4PositionController
  /// (PX4's defaults) with 0.2: sea states 3-4 on seeds 1-400 (4,800 landings) touchdown offset p95
  /// 0.216 -> 0.206 m at sea state 3 and 0.267 -> 0.256 m at sea state 4, unsafe 2 -> 2, aborted 0 -> 1;
  /// but all faults on seeds 1-4,500: unsafe 1 -> 3 (the 500 lost one, a hard contact through a
  /// range gap). With the TRUE pad acceleration (sim::Scenario::pad_oracle) the same scaling is worth
  /// 0.155 -> 0.128 m and 0.220 -> 0.174 m: it pays once the estimate is good; deckland's lags ~0.2 s.
  Scalar autopilot_xy_vel_d_acc = Scalar(0);

  // ---------------------------------------------------------------- yaw
  YawMode yaw_mode = YawMode::Constant;
  Scalar yaw_offset_rad = Scalar(0);               ///< AlignWithVessel: yaw = vessel heading + this
  Scalar yaw_rate_limit_radps = Scalar(0.5);       ///< rad/s

  // ---------------------------------------------------------------- inputs
  Scalar max_image_age_s = Scalar(0.5);   ///< s, older images (exposure to arrival) are TimeTooOld
  /// rad, sd of the host's attitude estimate: it turns into a position error
  /// of the pad proportional to its distance (0.35 deg: 3.7 cm at 6 m).
  Scalar attitude_sd_rad = Scalar(0.006);
  /// m, short-term sd of the host's position estimate between frames (an
  /// EKF's position error is smooth: it changes by ~1 cm per second).
  Scalar vehicle_position_sd_m = Scalar(0.005);
  /// s, the pad's track is extrapolated at most this far past its last
  /// measurement for control (beyond, the pad coasts: max_pad_follow_s, sway_prediction). In
  /// Compensation's approach and hold a pad coasting this long (or fsm.vision_stale_s, if shorter)
  /// backs off (climbs to the back-off height, max(min_deck_clearance_m, hold_height_m)) until it is
  /// tracked again, the heave filter measuring and the vehicle centred.
  Scalar max_pad_extrapolation_s = Scalar(0.6);
  /// s, past that the track goes on at its mean velocity (below), plus the track's last velocity about
  /// it decaying over 0.4 s (no step where the coast starts) and blended into the sway prediction
  /// (sway_prediction), until this long after the last measurement, and that velocity is fed
  /// forward: a vessel under way does not stop when the camera
  /// loses the pad (holding a world position there let the roll-bar run into the vehicle at 2 m/s of
  /// transit). Beyond it the pad is held where it was last predicted.
  Scalar max_pad_follow_s = Scalar(3.0);
  /// s, time constant of the pad's mean horizontal velocity (the track's velocity, low-passed while
  /// it is fresh): transit and drift pass, the wave-induced surge and sway (4-8 s) average out, so
  /// the continuation does not extrapolate a sway.
  Scalar pad_mean_velocity_tau_s = Scalar(8.0);
  /// m/s, the pad velocity is fed forward only once its sd is under this.
  Scalar feedforward_max_velocity_sd_mps = Scalar(0.25);
  /// m/s^2, sd of the pad acceleration in a second, more agile Singer track (pad_tracker's settings
  /// with this and feedforward_accel_tau_s) that gives the acceleration fed forward
  /// (velocity_feedforward): it takes every measurement the main track's gate lets through and
  /// restarts when the main track restarts, and is fed forward once it has had feedforward_accel_tau_s
  /// of measurements since (the main track's acceleration until then); the main track (its gate,
  /// position and velocity) is unchanged.
  /// The autopilot's position loop (PX4: MPC_XY_P 0.95/s, MPC_XY_VEL_P_ACC 1.8/s) follows the pad's
  /// wave-frequency surge and sway on the feed-forward alone, and the main track's acceleration lags
  /// the pad's by ~0.3 s: 0.46 m/s^2 rms error of the true 0.70 in Compensation at sea state 3, 0.54 of
  /// 0.88 at sea state 4; with 3 m/s^2 over 1.5 s 0.40 and 0.48. Centred more often, the vehicle starts
  /// its final descent: at sea state 4 Compensation timed out (40 s) over and over before.
  /// 10 m/s^2 (3 before, 2026-12-22): at sea state 4 the aborted landings were the vehicle backing
  /// off up to 11 times per 40-s attempt, about half of them off-centre (beyond
  /// fsm.compensation_lost_radius_m, mostly in the approach) and two fifths on the pad out of view
  /// (mostly in the hold); the acceleration fed forward lagged the pad's by 0.26 s, 0.20 s now. Sea
  /// states 3-4 on seeds 1-1600 (19,200 landings): aborted 15 -> 3, unsafe 20 -> 16, median time to
  /// land at sea state 4 4-6 s shorter; 6 and 20 m/s^2 did worse (15 and 12 unsafe on seeds 1-800,
  /// against 8 with 3 and 10 with 10). An sd of 0: the main track's acceleration is fed forward (the
  /// second track is not run).
  Scalar feedforward_accel_sd_mps2 = Scalar(10.0);
  /// s, correlation time of that track's acceleration (in [0.01, 100]).
  Scalar feedforward_accel_tau_s = Scalar(1.5);
  Scalar vision_height_sd_floor_m = Scalar(0.02);  ///< m, floor of the vision height sd fed to the heave filter
  Scalar land_detector_timeout_s = Scalar(0.5);    ///< s, a contact flag older than this is dropped
  /// m, a land-detector contact counts toward touchdown (Compensation ->
  /// Landing, motors off) only while the vehicle's own estimate agrees: the
  /// estimated gear height above the deck at most this, or a recent range
  /// reading in the sensor's dead zone (see contact_dead_zone_age_s). The
  /// default is the ultrasonic dead zone (0.2 m range = 0.1 m of gear height
  /// with the default mounting) plus a 0.1 m margin. A contact reported
  /// higher (a glitch, a stale or mis-wired flag) is ignored: never motors
  /// off in the air.
  Scalar contact_max_height_m = Scalar(0.2);
  /// s, a range reading in the dead zone (InDeadZone) at most this old, with
  /// no range reading accepted above the dead zone since, makes a contact
  /// consistent whatever the estimated height (the heave filter predicts
  /// blind through the dead zone and can lag a rising deck by decimetres).
  Scalar contact_dead_zone_age_s = Scalar(0.3);
  /// Consecutive range readings in the dead zone (none reaching the filter in
  /// between) that the dead-zone evidence above needs: one floor-value spike
  /// is not enough.
  int contact_dead_zone_readings = 2;

  static FusionParams<Scalar> default_fusion() noexcept {
    FusionParams<Scalar> f;
    f.joint_direct_seed = false;
    return f;
  }
  static PadTrackerParams<Scalar> default_pad_tracker() noexcept {
    PadTrackerParams<Scalar> p;
    p.min_position_sd_m = Scalar(0.005);
    return p;
  }
  static HeaveFilterParams<Scalar> default_heave() noexcept {
    HeaveFilterParams<Scalar> h;
    // A small hull's deck moves with short waves and pitch too: its vertical
    // acceleration has an sd of ~0.7-1.0 m/s^2 from sea state 2 up, correlated
    // over a few tenths of a second (measured on sim::VesselMotion).
    h.deck_accel_sd_mps2 = Scalar(1.0);
    h.deck_accel_tau_s = Scalar(0.3);
    return h;
  }
  static CircleSearchParams<Scalar> default_search() noexcept {
    CircleSearchParams<Scalar> p;
    p.speed_mps = Scalar(2.0);  // v_s (the paper gives none): the camera sees ~8 m x 6 m from the search height
    // circles 2 m apart: still inside that 6 m footprint (no gap), and a pad 10 m from the centre
    // is reached in ~5 circles (~150 s at 2 m/s) instead of 20 at the paper's 0.5 m (~1,000 s)
    p.radius_step_m = Scalar(2.0);
    return p;
  }
  static PiTrackerParams<Scalar> default_pi() noexcept {
    PiTrackerParams<Scalar> p;
    p.k_p = Scalar(1.0);  // the setpoint on the pad itself (the paper gives no K_P)
    return p;
  }
  static PlacementParams<Scalar> default_placement() noexcept {
    PlacementParams<Scalar> p;
    p.distance_m = Scalar(1.5);  // the pad stays well inside the view from the start height
    return p;
  }
  static AltitudeStepParams<Scalar> default_steps() noexcept {
    AltitudeStepParams<Scalar> s;
    s.min_step_interval_s = 0.2;
    return s;
  }
  static FsmParams default_fsm() noexcept {
    FsmParams f;
    f.touchdown_height_m = 0.0;  // deckland cuts the motors at contact (or at a zero height the range sensor measured)
    f.search_height_m = 7.5;     // the 0.30 m tags are ~21 px from there: seen, with a wide view
    // Every back-off that ends in a retry costs one; with vision dropouts of up to 3 s and range
    // bursts (all-faults campaign, 5,000 landings) 3 retries aborted 1.0 % of the landings, 5 0.1 %.
    // Each retry starts from a safe height (min_deck_clearance_m), so more of them add no risk.
    f.max_retries = 5;
    return f;
  }

  /// The defaults with every beyond-the-paper feature switched off.
  [[nodiscard]] static LandingParams paper() noexcept {
    LandingParams p;
    p.fusion.method = FusionMethod::PaperLinear;
    p.latency_compensation = false;
    p.velocity_feedforward = false;
    p.feedforward_accel_sd_mps2 = Scalar(0);  // no feed-forward, so no second track to run
    p.deck_prediction = false;
    p.sway_prediction = false;
    p.gate_pad_measurements = false;
    p.use_vehicle_acceleration = false;
    p.search_follows_vessel = false;
    p.search.radius_step_m = Scalar(0.5);  // the paper's 0.5 m between circles
    p.controlled_touchdown = false;
    p.min_deck_clearance_m = Scalar(0);
    p.blind_climb_mps = Scalar(0);
    p.off_pad_clearance_m = Scalar(0);
    p.final_descent_range_timeout_s = std::numeric_limits<Scalar>::infinity();
    p.final_descent_max_lead_m = Scalar(0);
    p.dead_zone_floor_age_s = Scalar(0);
    p.final_descent_coast_min_height_m = std::numeric_limits<Scalar>::infinity();
    // no back-off: off-centre, stale vision or an unhealthy heave filter is pad lost
    p.fsm.lost_debounce_s = 0.5;
    p.fsm.off_centre_timeout_s = p.fsm.lost_debounce_s;
    p.fsm.compensation_coast_s = p.fsm.vision_stale_s;
    p.fsm.max_retries = FsmParams{}.max_retries;  // 3
    // The basic Kalman filter: constant velocity (white deck acceleration), ultrasonic only.
    p.heave.deck_accel_tau_s = Scalar(0.05);
    p.heave.deck_accel_sd_mps2 = Scalar(2.0);   // PSD 2 sd^2 tau = 0.4 m^2/s^3
    p.heave.range_use_beyond_trusted = false;
    p.heave.range_jump_m = Scalar(0);           // every reading goes to the gate
    p.heave.range_confirm_nis = Scalar(0);      // ... and the gate alone decides
    p.heave.range_retract_window_s = 0.0;       // ... once: no fused reading is retracted
    p.heave.reinit_consistency_rate_mps = Scalar(0);  // a fixed consistency tolerance, no cross-source restart
    p.heave.reinit_consistency_sd = Scalar(0);
    p.heave.reinit_cross_source_s = 0.0;
    p.pad_tracker.retract_window_s = 0.0;     // no fused pose is retracted either
    p.fsm.compensation_height_m = 0.65;         // the ultrasonic (0.1 m above the gear) trusted under 0.75 m
    p.fsm.tracking_height_m = 0.55;
    p.fsm.touchdown_height_m = 0.05;            // "very low" thresholds: the motors cut 5 cm above the pad
    p.fsm.touchdown_height_measured = false;    // on the filter's height, measured or not
    p.fsm.landing_rel_speed_mps = 0.3;
    return p;
  }

  /// The first bad field, or ok().
  [[nodiscard]] ParamsError validate() const noexcept {
    auto pos = [](Scalar v) { return std::isfinite(v) && v > Scalar(0); };
    if (!body_T_camera.matrix().allFinite() || !is_rotation<Scalar>(body_T_camera.linear(), Scalar(1e-3)))
      return {"", "body_T_camera"};
    if (!body_t_range_sensor.allFinite()) return {"", "body_t_range_sensor"};
    if (!std::isfinite(gear_bottom_z_body_m) || gear_bottom_z_body_m < body_t_range_sensor.z())
      return {"", "gear_bottom_z_body_m"};
    if (!camera.valid()) return {"", "camera"};
    if (const char* f = fusion.validate()) return {"fusion", f};
    if (const char* f = pad_tracker.validate()) return {"pad_tracker", f};
    if (const char* f = heave.validate()) return {"heave", f};
    if (const char* f = deck_predictor.validate()) return {"deck_predictor", f};
    if (const char* f = deck_accel_predictor.validate()) return {"deck_accel_predictor", f};
    if (const char* f = pi.validate()) return {"pi", f};
    if (const char* f = compensation.validate()) return {"compensation", f};
    if (const char* f = placement.validate()) return {"placement", f};
    if (const char* f = search.validate()) return {"search", f};
    if (const char* f = slanted.validate()) return {"slanted", f};
    if (const char* f = steps.validate()) return {"steps", f};
    if (const char* f = fsm.validate()) return {"fsm", f};
    if (!pos(rendezvous_height_m)) return {"", "rendezvous_height_m"};
    if (!pos(start_height_m)) return {"", "start_height_m"};
    if (!pos(abort_height_m)) return {"", "abort_height_m"};
    if (!pos(landing_drop_m)) return {"", "landing_drop_m"};
    if (std::isinf(deck_z_hint_m)) return {"", "deck_z_hint_m"};
    if (!pos(compensation_descent_mps) || compensation_descent_mps > Scalar(2)) return {"", "compensation_descent_mps"};
    if (!pos(hold_height_m) || hold_height_m >= Scalar(fsm.compensation_height_m)) return {"", "hold_height_m"};
    if (!pos(touchdown_speed_mps) || touchdown_speed_mps > Scalar(1)) return {"", "touchdown_speed_mps"};
    if (!pos(quiet_deck_speed_mps)) return {"", "quiet_deck_speed_mps"};
    if (!(std::isfinite(min_deck_clearance_m) && min_deck_clearance_m >= Scalar(0) &&
          min_deck_clearance_m < Scalar(fsm.compensation_height_m)))
      return {"", "min_deck_clearance_m"};
    if (!pos(backoff_climb_mps) || backoff_climb_mps > Scalar(3)) return {"", "backoff_climb_mps"};
    if (!(std::isfinite(off_pad_clearance_m) && off_pad_clearance_m >= Scalar(0) && off_pad_clearance_m <= Scalar(20)))
      return {"", "off_pad_clearance_m"};
    if (!pos(off_pad_radius_m)) return {"", "off_pad_radius_m"};
    if (!(std::isfinite(off_pad_lookahead_s) && off_pad_lookahead_s >= Scalar(0) && off_pad_lookahead_s <= Scalar(5)))
      return {"", "off_pad_lookahead_s"};
    if (!(off_pad_vision_age_s > Scalar(0))) return {"", "off_pad_vision_age_s"};  // NaN too; Infinity = off
    if (!(std::isfinite(heave_backoff_after_s) && heave_backoff_after_s >= Scalar(0))) return {"", "heave_backoff_after_s"};
    if (!(blind_hold_after_s >= Scalar(0))) return {"", "blind_hold_after_s"};  // NaN fails, +inf is off
    if (!(final_descent_range_timeout_s > Scalar(0))) return {"", "final_descent_range_timeout_s"};  // same
    if (!(std::isfinite(final_descent_max_lead_m) && final_descent_max_lead_m >= Scalar(0)))
      return {"", "final_descent_max_lead_m"};
    if (!(std::isfinite(dead_zone_floor_age_s) && dead_zone_floor_age_s >= Scalar(0)))
      return {"", "dead_zone_floor_age_s"};
    if (!(std::isfinite(blind_climb_mps) && blind_climb_mps >= Scalar(0) && blind_climb_mps <= Scalar(100)))
      return {"", "blind_climb_mps"};
    if (!pos(final_descent_max_vision_age_s)) return {"", "final_descent_max_vision_age_s"};
    if (!(final_descent_coast_min_height_m >= Scalar(0)))  // NaN fails, +inf is off
      return {"", "final_descent_coast_min_height_m"};
    if (!(std::isfinite(max_touchdown_wait_s) && max_touchdown_wait_s >= Scalar(0))) return {"", "max_touchdown_wait_s"};
    if (!pos(touchdown_timing_tol_s)) return {"", "touchdown_timing_tol_s"};
    if (!(final_descent_overrun_s >= Scalar(0))) return {"", "final_descent_overrun_s"};  // NaN too
    if (!std::isfinite(final_descent_overrun_min_fall_mps)) return {"", "final_descent_overrun_min_fall_mps"};
    if (!(std::isfinite(crest_min_decel_mps2) && crest_min_decel_mps2 >= Scalar(0))) return {"", "crest_min_decel_mps2"};
    if (!(std::isfinite(untimed_hold_s) && untimed_hold_s >= Scalar(0))) return {"", "untimed_hold_s"};
    if (!pos(autopilot_z_p)) return {"", "autopilot_z_p"};
    if (!(std::isfinite(autopilot_xy_vel_d_acc) && autopilot_xy_vel_d_acc >= Scalar(0) &&
          autopilot_xy_vel_d_acc <= Scalar(10)))
      return {"", "autopilot_xy_vel_d_acc"};
    if (yaw_mode != YawMode::Constant && yaw_mode != YawMode::AlignWithVessel) return {"", "yaw_mode"};
    if (!std::isfinite(yaw_offset_rad)) return {"", "yaw_offset_rad"};
    if (!pos(yaw_rate_limit_radps)) return {"", "yaw_rate_limit_radps"};
    if (!pos(max_image_age_s)) return {"", "max_image_age_s"};
    if (!(std::isfinite(attitude_sd_rad) && attitude_sd_rad >= Scalar(0))) return {"", "attitude_sd_rad"};
    if (!(std::isfinite(vehicle_position_sd_m) && vehicle_position_sd_m >= Scalar(0)))
      return {"", "vehicle_position_sd_m"};
    if (!pos(max_pad_extrapolation_s)) return {"", "max_pad_extrapolation_s"};
    if (!pos(sway_blend_s)) return {"", "sway_blend_s"};
    if (!pos(coast_decay_s)) return {"", "coast_decay_s"};
    if (!pos(sway_max_sd)) return {"", "sway_max_sd"};
    if (!(sway_gate_m > Scalar(0))) return {"", "sway_gate_m"};  // NaN too; Infinity = off
    if (!(std::isfinite(sway_gate_max_gap_s) && sway_gate_max_gap_s >= 0.0)) return {"", "sway_gate_max_gap_s"};
    if (sway_max_skips < 0 || sway_max_skips > 1000) return {"", "sway_max_skips"};
    if (!(std::isfinite(max_pad_follow_s) && max_pad_follow_s >= max_pad_extrapolation_s && max_pad_follow_s <= 60))
      return {"", "max_pad_follow_s"};
    if (!pos(pad_mean_velocity_tau_s)) return {"", "pad_mean_velocity_tau_s"};
    if (!pos(feedforward_max_velocity_sd_mps)) return {"", "feedforward_max_velocity_sd_mps"};
    if (!(std::isfinite(feedforward_accel_sd_mps2) && feedforward_accel_sd_mps2 >= Scalar(0) &&
          feedforward_accel_sd_mps2 <= Scalar(100)))
      return {"", "feedforward_accel_sd_mps2"};
    if (!(std::isfinite(feedforward_accel_tau_s) && feedforward_accel_tau_s >= Scalar(0.01) &&
          feedforward_accel_tau_s <= Scalar(100)))
      return {"", "feedforward_accel_tau_s"};
    if (!pos(vision_height_sd_floor_m)) return {"", "vision_height_sd_floor_m"};
    if (!pos(land_detector_timeout_s)) return {"", "land_detector_timeout_s"};
    if (!(std::isfinite(contact_max_height_m) && contact_max_height_m >= Scalar(0)))
      return {"", "contact_max_height_m"};
    if (!pos(contact_dead_zone_age_s)) return {"", "contact_dead_zone_age_s"};
    if (contact_dead_zone_readings < 1) return {"", "contact_dead_zone_readings"};
    return {};
  }
};

}  // namespace deckland
