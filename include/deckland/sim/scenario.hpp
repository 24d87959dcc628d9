// deckland/sim/scenario.hpp — what one simulated landing is, and how it ended.
//
// A Scenario is every condition of one flight (sea, vessel motion, wind,
// sensors, faults, seed); an Outcome classifies its end as the issue defines:
//   landed        on the pad, clear of the roll-bar, relative vertical speed
//                 at contact at most 1.0 m/s (the landing gear's limit)
//   hard_landing  on the pad, faster
//   missed_pad    the gear touched the deck off the pad, or the water
//   hit_rollbar   the vehicle touched the roll-bar
//   aborted       the controller gave up and holds a safe height (no contact)
//   timeout       none of the above within the scenario's duration
// Units: m, s, rad, m/s.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "deckland/core/frames.hpp"
#include "deckland/core/types.hpp"
#include "deckland/sim/sea_state.hpp"
#include "deckland/sim/vessel.hpp"

namespace deckland::sim {

enum class Outcome : std::uint8_t { Landed, HardLanding, MissedPad, HitRollbar, Aborted, Timeout };
inline constexpr int kOutcomeCount = 6;

[[nodiscard]] constexpr const char* to_string(Outcome o) noexcept {
  switch (o) {
    case Outcome::Landed: return "landed";
    case Outcome::HardLanding: return "hard_landing";
    case Outcome::MissedPad: return "missed_pad";
    case Outcome::HitRollbar: return "hit_rollbar";
    case Outcome::Aborted: return "aborted";
    case Outcome::Timeout: return "timeout";
  }
  return "unknown";
}

/// A diagnostic bound, never a way to land: the TRUE deck motion replaces the
/// controller's estimate of it in what the autopilot is sent, to measure how
/// much of a touchdown-speed figure is the estimate's and how much is the
/// sea's. In Compensation (its approach, hold and final descent; not its
/// back-off nor a blind hold, which hold the world height on purpose) the
/// vertical velocity feed-forward gets the true deck velocity in place of the
/// controller's estimate (Eq. 6; the controller's own relative part is kept)
/// and the vertical acceleration feed-forward becomes the true deck
/// acceleration. LandingController only (the baseline sends no deck motion);
/// the paper's method sends no vertical feed-forward, so nothing changes;
/// replayed vessel motion takes no oracle. The phase is the controller's
/// telemetry, which it sets before the step's setpoint: on the first control
/// step of a back-off (two physics ticks) the oracle still applies.
enum class DeckOracle : std::uint8_t {
  Off,               ///< the controller's own estimates (every figure in the README but the bounds)
  Vertical,          ///< the truth throughout, through the range sensor's blind zone too
  VerticalMeasured,  ///< the truth only while the range sensor's true range is beyond its dead zone
};

[[nodiscard]] constexpr const char* to_string(DeckOracle o) noexcept {
  switch (o) {
    case DeckOracle::Off: return "off";
    case DeckOracle::Vertical: return "deck";
    case DeckOracle::VerticalMeasured: return "deck-measured";
  }
  return "unknown";
}

/// Faults injected during a landing (issue: reliability). All off by default.
struct Faults {
  bool vision_dropouts = false;      ///< 0.5-3 s without any detection, at random times
  bool false_detections = false;     ///< a valid id whose corners are those of another place
  bool pose_flips = false;           ///< a tag's corners rotated by one (its pose flipped by 90 deg)
  bool range_spike_bursts = false;   ///< bursts of wrong ultrasonic readings
  bool range_dropout_bursts = false; ///< bursts of missing ultrasonic readings
  bool random_latency = false;       ///< camera latency drawn in [0, 0.2] s per frame
  bool gnss_jump = false;            ///< the vessel fix jumps 5 m once
  /// three discrete gusts of 4-10 m/s for 2-6 s: the first 5-40 s into the flight, each next 10-40 s
  /// after the one before ends (until 2026-12-25 they started 20 s to duration - 20 s in, after most
  /// landings had ended)
  bool strong_gusts = false;
  [[nodiscard]] bool any() const noexcept {
    return vision_dropouts || false_detections || pose_flips || range_spike_bursts || range_dropout_bursts ||
           random_latency || gnss_jump || strong_gusts;
  }
  [[nodiscard]] static Faults all() noexcept {
    Faults f;
    f.vision_dropouts = f.false_detections = f.pose_flips = f.range_spike_bursts = f.range_dropout_bursts =
        f.random_latency = f.gnss_jump = f.strong_gusts = true;
    return f;
  }
};

struct Scenario {
  std::uint64_t seed = 1;
  double hs_m = significant_wave_height_m(3);  ///< significant wave height (default: sea state 3)
  double wave_direction_rad = 0.0;             ///< NED, where the waves travel toward
  double vessel_heading_rad = 0.0;             ///< NED mean heading of the vessel
  double drift_mps = 0.21;                     ///< the paper's run: 0.21 m/s lateral drift
  double drift_direction_rad = 0.5 * kPi<double>;  ///< relative to the heading (+pi/2: to starboard)
  double transit_mps = 0.0;                    ///< forward speed along the heading
  double wind_mps = 0.0;                       ///< mean wind
  double wind_direction_rad = 0.0;             ///< NED, where it blows toward
  double gust_mps = 0.0;                       ///< gust sd
  double latency_s = 0.05;                     ///< camera exposure-to-host latency
  /// Vessel GNSS bias added to its random error, m: the rendezvous point is
  /// this far from the pad, so the pad may not be in view and the search runs.
  double start_offset_m = 6.0;
  double duration_s = 300.0;                   ///< simulated time limit
  double start_distance_m = 25.0;              ///< vehicle start: this far from the vessel ...
  double start_height_m = 10.0;                ///< ... and this high above the water
  double land_detector_delay_s = 0.1;          ///< the host's land detector reports contact this late
  /// The host knows the deck's calm height (it took off from it: PX4's z = 0
  /// at home): LandingParams::deck_z_hint_m is set to it, with the host's own
  /// vertical navigation error. False: the vessel GNSS fix's down (3 m sd).
  bool host_knows_deck_height = true;
  Faults faults{};
  DeckOracle deck_oracle = DeckOracle::Off;  ///< a diagnostic bound (see DeckOracle); Off to land
  /// A diagnostic bound like deck_oracle, for the touchdown offset: in Compensation, while deckland
  /// feeds a horizontal acceleration forward, the autopilot gets the pad's TRUE horizontal acceleration
  /// instead (the pad's true velocity differenced over the physics tick) times (1 + the simulated
  /// autopilot's Px4PositionControllerParams::xy_vel_d_acc), which that autopilot needs to follow it
  /// exactly (LandingParams::autopilot_xy_vel_d_acc); position and velocity stay the controller's.
  /// Other controllers: no effect. Replayed vessel motion takes none. False to land.
  bool pad_oracle = false;
  /// Replayed vessel telemetry (t, north, east, down, roll, pitch, yaw); empty = synthetic motion.
  std::vector<TelemetrySample> replay{};
  bool replay_has_heave = false;
};

/// What happened at the first contact with anything.
struct Touchdown {
  bool happened = false;
  double t_s = std::numeric_limits<double>::quiet_NaN();
  Vec3<double> gear_platform_m = Vec3<double>::Zero();  ///< gear centre in the pad frame
  Vec3<double> gear_vessel_m = Vec3<double>::Zero();    ///< gear centre in the vessel frame
  double offset_m = std::numeric_limits<double>::quiet_NaN();  ///< horizontal distance to the pad centre
  double rel_vz_mps = std::numeric_limits<double>::quiet_NaN();  ///< closing speed along the deck normal
  double tilt_deg = std::numeric_limits<double>::quiet_NaN();    ///< deck tilt at contact
  bool on_pad = false;
  bool on_deck = false;
  bool water = false;
  bool rollbar = false;
};

struct FlightResult {
  Outcome outcome = Outcome::Timeout;
  Touchdown touchdown{};
  double time_to_land_s = std::numeric_limits<double>::quiet_NaN();  ///< start to contact on the pad
  int retries = 0;
  double sim_time_s = 0.0;
  double min_abort_height_m = std::numeric_limits<double>::quiet_NaN();  ///< lowest height above the water while Aborted
  [[nodiscard]] bool landed() const noexcept { return outcome == Outcome::Landed; }
};

}  // namespace deckland::sim
