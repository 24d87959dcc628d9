// deckland/fsm/landing_fsm.hpp — the landing decision logic as one table.
//
// The paper's eight states (Sec. 3.4, Fig. 4) — Initialization, Searching,
// Tracking, Hovering, Descending, Ascending, Compensation, Landing — plus
// what a real autopilot needs around them: Rendezvous before (fly to the
// vessel's GNSS position), Landed after (touchdown confirmed) and Aborted (the
// retries are used up: hold a safe height above the last known pad position).
// Landed and Aborted are terminal; every other state has a time-out row.
//
// Guards are pure functions of a `LandingSnapshot` (what the controller
// knows this step) and `FsmParams` (thresholds). Heights are of the landing
// gear's bottom above the pad surface (m, up positive); horizontal errors in
// m; times in s.
//
// Unlike the estimators, the snapshot and the thresholds are not templated on
// Scalar: the table compares, it does not integrate, and its times are
// durations of TimeS stamps (double in every instantiation). A
// LandingController<float> fills the snapshot from its float state.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>

#include "deckland/fsm/transition_table.hpp"

namespace deckland {

enum class LandingState : std::uint8_t {
  Rendezvous,
  Initialization,
  Searching,
  Tracking,
  Hovering,
  Descending,
  Ascending,
  Compensation,
  Landing,
  Landed,
  Aborted,
};
inline constexpr std::size_t kLandingStateCount = 11;

enum class LandingGuard : std::uint8_t {
  NearVessel,            ///< within rendezvous_radius_m of the vessel's GNSS position
  PadSeen,               ///< the pad in frames_to_see consecutive frames, fresh, one of them since entering the state
  PadNotFound,           ///< Initialization: no pad within init_wait_s
  VisionStale,           ///< the pad was seen, but not for vision_stale_s (paper: 1 s)
  VisionBackPlaced,      ///< Hovering: vision fresh again, placement done
  VisionBackUnplaced,    ///< Hovering: vision fresh again, placement not done
  Placed,                ///< in front of the pad (Eqs. 10-11) within tolerance for placement_hold_s
  ReadyToCompensate,     ///< under compensation_height_m, centred, heave filter healthy
  CentredHigh,           ///< centred for frames_centred frames, above tracking_height_m
  LostLow,               ///< no pad for frames_missed frames below ascend_below_height_m
  AtTrackingHeight,      ///< Descending reached tracking_height_m
  NotCentred,            ///< Descending: the horizontal error grew past descend_abort_radius_m
  TouchdownReady,        ///< contact, or a (measured) height under touchdown_height_m with |v_rel| under landing_rel_speed_mps
  TouchdownConfirmed,    ///< contact held for landed_confirm_s
  PadLost,               ///< Compensation: no vision for compensation_coast_s; heave filter unhealthy for lost_debounce_s; off-centre for off_centre_timeout_s
  PadLostNoRetriesLeft,  ///< PadLost with every retry used (listed before PadLost)
  ReachedSearchHeight,   ///< Ascending: back at search height without the pad
  SearchExhausted,       ///< Searching: the spiral reached its maximum radius
  Timeout,               ///< time in state over the state's limit
  TimeoutNoRetriesLeft,  ///< Timeout with every retry used (listed before Timeout)
};
inline constexpr std::size_t kLandingGuardCount = 20;

[[nodiscard]] constexpr const char* to_string(LandingState s) noexcept {
  switch (s) {
    case LandingState::Rendezvous: return "Rendezvous";
    case LandingState::Initialization: return "Initialization";
    case LandingState::Searching: return "Searching";
    case LandingState::Tracking: return "Tracking";
    case LandingState::Hovering: return "Hovering";
    case LandingState::Descending: return "Descending";
    case LandingState::Ascending: return "Ascending";
    case LandingState::Compensation: return "Compensation";
    case LandingState::Landing: return "Landing";
    case LandingState::Landed: return "Landed";
    case LandingState::Aborted: return "Aborted";
  }
  return "Unknown";
}

[[nodiscard]] constexpr const char* to_string(LandingGuard g) noexcept {
  switch (g) {
    case LandingGuard::NearVessel: return "near vessel";
    case LandingGuard::PadSeen: return "pad seen";
    case LandingGuard::PadNotFound: return "pad not found";
    case LandingGuard::VisionStale: return "vision stale";
    case LandingGuard::VisionBackPlaced: return "vision back, placed";
    case LandingGuard::VisionBackUnplaced: return "vision back, not placed";
    case LandingGuard::Placed: return "placed in front of the pad";
    case LandingGuard::ReadyToCompensate: return "low, centred, heave healthy";
    case LandingGuard::CentredHigh: return "centred above tracking height";
    case LandingGuard::LostLow: return "pad lost at low height";
    case LandingGuard::AtTrackingHeight: return "at tracking height";
    case LandingGuard::NotCentred: return "not centred";
    case LandingGuard::TouchdownReady: return "touchdown ready";
    case LandingGuard::TouchdownConfirmed: return "touchdown confirmed";
    case LandingGuard::PadLost: return "pad lost";
    case LandingGuard::PadLostNoRetriesLeft: return "pad lost, no retries left";
    case LandingGuard::ReachedSearchHeight: return "at search height, no pad";
    case LandingGuard::SearchExhausted: return "search exhausted";
    case LandingGuard::Timeout: return "time-out";
    case LandingGuard::TimeoutNoRetriesLeft: return "time-out, no retries left";
  }
  return "unknown";
}

/// Thresholds of the landing machine. Defaults from the paper where it gives
/// them (vision stale after 1 s, Sec. 3.4.4).
struct FsmParams {
  double vision_stale_s = 1.0;            ///< s, the paper's Hovering trigger
  double rendezvous_radius_m = 4.0;       ///< m, horizontal distance to the vessel fix that ends Rendezvous
  int frames_to_see = 3;                  ///< consecutive frames with the pad that count as "seen"
  double init_wait_s = 4.0;               ///< s in Initialization without the pad before Searching
  double placement_tolerance_m = 0.35;    ///< m from the placement point (Eqs. 10-11)
  double placement_hold_s = 1.0;          ///< s within tolerance that count as placed
  int frames_centred = 10;                ///< consecutive centred frames for Descending (paper: "N")
  double centred_radius_m = 0.15;         ///< m, horizontal error counted as centred
  double descend_abort_radius_m = 0.40;   ///< m, Descending gives up and tracks again beyond this
  int frames_missed = 10;                 ///< consecutive frames without the pad for Ascending (paper: "N")
  double ascend_below_height_m = 3.0;     ///< m, LostLow only below this height (paper: min tracking altitude)
  double tracking_height_m = 1.2;         ///< m, z_max of the slanted descent (Eqs. 15-16)
  double search_height_m = 6.0;           ///< m, height of the search circles
  double compensation_height_m = 1.4;     ///< m, under this (and centred, heave healthy) compensation starts
  double compensation_radius_m = 0.12;    ///< m, horizontal error that counts as centred for compensation
  double compensation_lost_radius_m = 0.35;  ///< m, off-centre beyond this in Compensation (see off_centre_timeout_s)
  /// s, an unhealthy heave filter this long in Compensation = pad lost. deckland backs off meanwhile
  /// (climbs to its deck clearance on the predicted deck); paper() sets 0.5.
  double lost_debounce_s = 2.0;
  /// s, vision stale this long in Compensation = pad lost (other states: vision_stale_s). deckland
  /// backs off once vision is stale (vision_stale_s; in the approach and hold already once the pad
  /// coasts, LandingParams::max_pad_extrapolation_s), following the predicted pad, and approaches again
  /// when it is back; paper() sets vision_stale_s (no back-off: stale is pad lost).
  double compensation_coast_s = 3.0;
  /// s, off-centre (beyond compensation_lost_radius_m) this long in Compensation = pad lost. deckland
  /// backs off meanwhile (climbs while it re-centres, then approaches again: not a retry, the pad is
  /// still in view); the paper's laws do not, and paper() sets lost_debounce_s.
  double off_centre_timeout_s = 3.0;
  double touchdown_height_m = 0.03;       ///< m, gear height under which (with slow v_rel) Landing starts
  bool touchdown_height_measured = true;  ///< ... only a height measured by the range sensor (height_measured):
                                          ///< never one dead-reckoned through its dead zone, where the motors cut
                                          ///< on a drifting estimate and the vehicle falls the rest (paper(): false)
  double landing_rel_speed_mps = 0.6;     ///< m/s, |v_rel| limit for Landing (the gear's limit is 1.0)
  double landed_confirm_s = 0.5;          ///< s of continuous contact that confirm the touchdown
  int max_retries = 3;                    ///< landing attempts restarted before Aborted
  // time-outs, s (Landed and Aborted are terminal and have none)
  double rendezvous_timeout_s = 300.0;
  double initialization_timeout_s = 40.0;
  double searching_timeout_s = 240.0;
  double tracking_timeout_s = 60.0;
  double hovering_timeout_s = 5.0;        ///< hovering that lasts longer goes to Searching
  double descending_timeout_s = 30.0;
  double ascending_timeout_s = 20.0;
  double compensation_timeout_s = 40.0;
  double landing_timeout_s = 1.5;         ///< no confirmed contact this long after Landing: retry

  /// nullptr when valid, else the name of the first bad field.
  [[nodiscard]] const char* validate() const noexcept {
    auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
    if (!pos(vision_stale_s)) return "vision_stale_s";
    if (!pos(rendezvous_radius_m)) return "rendezvous_radius_m";
    if (frames_to_see < 1) return "frames_to_see";
    if (!pos(init_wait_s)) return "init_wait_s";
    if (!pos(placement_tolerance_m)) return "placement_tolerance_m";
    if (!(std::isfinite(placement_hold_s) && placement_hold_s >= 0.0)) return "placement_hold_s";
    if (frames_centred < 1) return "frames_centred";
    if (!pos(centred_radius_m)) return "centred_radius_m";
    if (!(pos(descend_abort_radius_m) && descend_abort_radius_m >= centred_radius_m)) return "descend_abort_radius_m";
    if (frames_missed < 1) return "frames_missed";
    if (!pos(ascend_below_height_m)) return "ascend_below_height_m";
    if (!pos(tracking_height_m)) return "tracking_height_m";
    if (!(pos(search_height_m) && search_height_m > tracking_height_m)) return "search_height_m";
    if (!(pos(compensation_height_m) && compensation_height_m > tracking_height_m))
      return "compensation_height_m";
    if (!pos(compensation_radius_m)) return "compensation_radius_m";
    if (!(pos(compensation_lost_radius_m) && compensation_lost_radius_m > compensation_radius_m))
      return "compensation_lost_radius_m";
    if (!(std::isfinite(lost_debounce_s) && lost_debounce_s >= 0.0)) return "lost_debounce_s";
    if (!(std::isfinite(off_centre_timeout_s) && off_centre_timeout_s >= 0.0)) return "off_centre_timeout_s";
    if (!(std::isfinite(compensation_coast_s) && compensation_coast_s >= vision_stale_s && compensation_coast_s <= 60.0))
      return "compensation_coast_s";
    if (!(std::isfinite(touchdown_height_m) && touchdown_height_m >= 0.0)) return "touchdown_height_m";
    if (!pos(landing_rel_speed_mps)) return "landing_rel_speed_mps";
    if (!pos(landed_confirm_s)) return "landed_confirm_s";
    if (max_retries < 0 || max_retries > 100) return "max_retries";
    if (!pos(rendezvous_timeout_s)) return "rendezvous_timeout_s";
    if (!(pos(initialization_timeout_s) && initialization_timeout_s > init_wait_s)) return "initialization_timeout_s";
    if (!pos(searching_timeout_s)) return "searching_timeout_s";
    if (!pos(tracking_timeout_s)) return "tracking_timeout_s";
    if (!pos(hovering_timeout_s)) return "hovering_timeout_s";
    if (!pos(descending_timeout_s)) return "descending_timeout_s";
    if (!pos(ascending_timeout_s)) return "ascending_timeout_s";
    if (!pos(compensation_timeout_s)) return "compensation_timeout_s";
    if (!(pos(landing_timeout_s) && landing_timeout_s > landed_confirm_s)) return "landing_timeout_s";
    return nullptr;
  }

  /// The time-out of a state (infinite for the terminal ones).
  [[nodiscard]] constexpr double timeout_s(LandingState s) const noexcept {
    switch (s) {
      case LandingState::Rendezvous: return rendezvous_timeout_s;
      case LandingState::Initialization: return initialization_timeout_s;
      case LandingState::Searching: return searching_timeout_s;
      case LandingState::Tracking: return tracking_timeout_s;
      case LandingState::Hovering: return hovering_timeout_s;
      case LandingState::Descending: return descending_timeout_s;
      case LandingState::Ascending: return ascending_timeout_s;
      case LandingState::Compensation: return compensation_timeout_s;
      case LandingState::Landing: return landing_timeout_s;
      case LandingState::Landed:
      case LandingState::Aborted: return std::numeric_limits<double>::infinity();
    }
    return std::numeric_limits<double>::infinity();
  }
};

/// What the controller knows this step: the only input of the guards. NaN
/// means "unknown" for the doubles; a guard that needs an unknown value does
/// not hold.
struct LandingSnapshot {
  LandingState state = LandingState::Rendezvous;
  double time_in_state_s = 0.0;
  // rendezvous
  double vessel_distance_m = std::numeric_limits<double>::quiet_NaN();  ///< horizontal, to the vessel fix
  // vision
  double vision_age_s = std::numeric_limits<double>::infinity();  ///< since the last good fused pose
  bool pad_seen_since_entry = false;     ///< a good pose since entering this state (entering with fresh vision counts, but for Ascending)
  int frames_seen = 0;                   ///< consecutive camera frames with a good pose
  int frames_missed = 0;                 ///< consecutive camera frames without one
  int tags_seen = 0;                     ///< tags used in the last good pose
  double horizontal_error_m = std::numeric_limits<double>::quiet_NaN();  ///< vehicle to pad centre, now
  int frames_centred = 0;                ///< consecutive frames within centred_radius_m
  bool placed = false;                   ///< placement done (latched by the controller)
  double placement_error_m = std::numeric_limits<double>::quiet_NaN();  ///< to the placement point
  double time_placed_s = 0.0;            ///< continuous time within placement_tolerance_m
  // heights and heave
  double height_m = std::numeric_limits<double>::quiet_NaN();  ///< gear above the pad surface
  bool heave_healthy = false;
  bool height_measured = false;          ///< height_m rests on a fresh trusted range reading (not the blind zone)
  double heave_unhealthy_s = 0.0;        ///< continuous time the heave filter has been unhealthy
  double off_centre_s = 0.0;             ///< continuous time beyond compensation_lost_radius_m
  double rel_vz_mps = std::numeric_limits<double>::quiet_NaN();  ///< v_vehicle_z - v_deck_z (NED)
  // touchdown
  bool contact = false;                  ///< land detector / contact switch
  double contact_s = 0.0;                ///< continuous contact time
  // bookkeeping
  int retries = 0;                       ///< landing attempts restarted so far
  bool search_exhausted = false;
  bool at_search_height = false;         ///< Ascending: the reference reached search_height_m
};

/// Does guard `g` hold for this snapshot? A pure function.
[[nodiscard]] inline bool guard_holds(LandingGuard g, const LandingSnapshot& s, const FsmParams& p) noexcept {
  const bool vision_fresh = s.vision_age_s <= p.vision_stale_s;
  const bool seen = s.frames_seen >= p.frames_to_see && vision_fresh && s.pad_seen_since_entry;
  const bool retries_left = s.retries < p.max_retries;
  const bool timed_out = s.time_in_state_s > p.timeout_s(s.state);
  // (PadLost is a Compensation guard: there vision may coast up to compensation_coast_s)
  const bool pad_lost = !(s.vision_age_s <= p.compensation_coast_s) || s.heave_unhealthy_s > p.lost_debounce_s ||
                        s.off_centre_s > p.off_centre_timeout_s;
  switch (g) {
    case LandingGuard::NearVessel: return s.vessel_distance_m <= p.rendezvous_radius_m;
    case LandingGuard::PadSeen: return seen;
    case LandingGuard::PadNotFound: return !s.pad_seen_since_entry && s.time_in_state_s > p.init_wait_s;
    case LandingGuard::VisionStale:
      // In Initialization only once the pad was seen there (not seeing it at all is PadNotFound).
      if (s.state == LandingState::Initialization && !s.pad_seen_since_entry) return false;
      return !vision_fresh;
    case LandingGuard::VisionBackPlaced: return seen && s.placed;
    case LandingGuard::VisionBackUnplaced: return seen && !s.placed;
    case LandingGuard::Placed: return vision_fresh && s.time_placed_s >= p.placement_hold_s;
    case LandingGuard::ReadyToCompensate:
      return vision_fresh && s.heave_healthy && s.height_m < p.compensation_height_m &&
             s.horizontal_error_m <= p.compensation_radius_m;
    case LandingGuard::CentredHigh:
      return vision_fresh && s.frames_centred >= p.frames_centred && s.height_m > p.tracking_height_m;
    case LandingGuard::LostLow: return s.frames_missed >= p.frames_missed && s.height_m < p.ascend_below_height_m;
    case LandingGuard::AtTrackingHeight: return s.height_m <= p.tracking_height_m;
    case LandingGuard::NotCentred: return !(s.horizontal_error_m <= p.descend_abort_radius_m);
    case LandingGuard::TouchdownReady:
      return s.contact || (s.heave_healthy && (s.height_measured || !p.touchdown_height_measured) &&
                           s.height_m <= p.touchdown_height_m &&
                           std::abs(s.rel_vz_mps) <= p.landing_rel_speed_mps &&
                           s.horizontal_error_m <= p.compensation_lost_radius_m);
    case LandingGuard::TouchdownConfirmed: return s.contact && s.contact_s >= p.landed_confirm_s;
    case LandingGuard::PadLost: return pad_lost;
    case LandingGuard::PadLostNoRetriesLeft: return pad_lost && !retries_left;
    case LandingGuard::ReachedSearchHeight: return s.at_search_height;
    case LandingGuard::SearchExhausted: return s.search_exhausted;
    case LandingGuard::Timeout: return timed_out;
    case LandingGuard::TimeoutNoRetriesLeft: return timed_out && !retries_left;
  }
  return false;
}

/// The landing machine: rows in priority order per state (first match wins).
/// It reads like the paper's Fig. 4 with the rendezvous, retries and the
/// terminal states added. Rows into Ascending from Tracking, Compensation and
/// Landing are retries (the controller counts them).
using LandingTransition = fsm::Transition<LandingState, LandingGuard>;
inline constexpr std::array<LandingTransition, 36> kLandingTable{{
    // Rendezvous: fly to the vessel's GNSS position
    {LandingState::Rendezvous, LandingGuard::PadSeen, LandingState::Initialization},
    {LandingState::Rendezvous, LandingGuard::NearVessel, LandingState::Initialization},
    {LandingState::Rendezvous, LandingGuard::Timeout, LandingState::Aborted},
    // Initialization (3.4.1): reach the start height, look, place in front of the pad
    {LandingState::Initialization, LandingGuard::PadNotFound, LandingState::Searching},
    {LandingState::Initialization, LandingGuard::VisionStale, LandingState::Hovering},
    {LandingState::Initialization, LandingGuard::Placed, LandingState::Tracking},
    {LandingState::Initialization, LandingGuard::Timeout, LandingState::Searching},
    // Searching (3.4.2): expanding circles until the pad is seen
    {LandingState::Searching, LandingGuard::PadSeen, LandingState::Initialization},
    {LandingState::Searching, LandingGuard::SearchExhausted, LandingState::Aborted},
    {LandingState::Searching, LandingGuard::Timeout, LandingState::Aborted},
    // Tracking (3.4.3): horizontal PI, slanted descent to z_max
    {LandingState::Tracking, LandingGuard::LostLow, LandingState::Ascending},
    {LandingState::Tracking, LandingGuard::VisionStale, LandingState::Hovering},
    {LandingState::Tracking, LandingGuard::ReadyToCompensate, LandingState::Compensation},
    {LandingState::Tracking, LandingGuard::CentredHigh, LandingState::Descending},
    {LandingState::Tracking, LandingGuard::TimeoutNoRetriesLeft, LandingState::Aborted},
    {LandingState::Tracking, LandingGuard::Timeout, LandingState::Ascending},
    // Hovering (3.4.4): vision older than 1 s, hold position
    {LandingState::Hovering, LandingGuard::VisionBackPlaced, LandingState::Tracking},
    {LandingState::Hovering, LandingGuard::VisionBackUnplaced, LandingState::Initialization},
    {LandingState::Hovering, LandingGuard::Timeout, LandingState::Searching},
    // Descending (3.4.5): centred but above z_max, 0.1 m steps down
    {LandingState::Descending, LandingGuard::LostLow, LandingState::Ascending},
    {LandingState::Descending, LandingGuard::VisionStale, LandingState::Hovering},
    {LandingState::Descending, LandingGuard::ReadyToCompensate, LandingState::Compensation},
    {LandingState::Descending, LandingGuard::NotCentred, LandingState::Tracking},
    {LandingState::Descending, LandingGuard::AtTrackingHeight, LandingState::Tracking},
    {LandingState::Descending, LandingGuard::Timeout, LandingState::Tracking},
    // Ascending (3.4.6): pad lost low, 0.1 m steps up
    {LandingState::Ascending, LandingGuard::PadSeen, LandingState::Tracking},
    {LandingState::Ascending, LandingGuard::ReachedSearchHeight, LandingState::Searching},
    {LandingState::Ascending, LandingGuard::Timeout, LandingState::Searching},
    // Compensation (3.4.7): follow the heave, controlled relative descent
    {LandingState::Compensation, LandingGuard::TouchdownReady, LandingState::Landing},
    {LandingState::Compensation, LandingGuard::PadLostNoRetriesLeft, LandingState::Aborted},
    {LandingState::Compensation, LandingGuard::PadLost, LandingState::Ascending},
    {LandingState::Compensation, LandingGuard::TimeoutNoRetriesLeft, LandingState::Aborted},
    {LandingState::Compensation, LandingGuard::Timeout, LandingState::Ascending},
    // Landing (3.4.8): motors to minimum; confirmed contact ends it
    {LandingState::Landing, LandingGuard::TouchdownConfirmed, LandingState::Landed},
    {LandingState::Landing, LandingGuard::TimeoutNoRetriesLeft, LandingState::Aborted},
    {LandingState::Landing, LandingGuard::Timeout, LandingState::Ascending},
}};

// The table is compile-time data; these are its contracts.
static_assert(fsm::no_shadowed_rows(kLandingTable), "a (state, guard) pair appears twice: the second row could never fire");
static_assert(fsm::rows_from(kLandingTable, LandingState::Landed) == 0, "Landed is terminal");
static_assert(fsm::rows_from(kLandingTable, LandingState::Aborted) == 0, "Aborted is terminal");
static_assert(fsm::has_row(kLandingTable, LandingState::Rendezvous, LandingGuard::Timeout) &&
                  fsm::has_row(kLandingTable, LandingState::Initialization, LandingGuard::Timeout) &&
                  fsm::has_row(kLandingTable, LandingState::Searching, LandingGuard::Timeout) &&
                  fsm::has_row(kLandingTable, LandingState::Tracking, LandingGuard::Timeout) &&
                  fsm::has_row(kLandingTable, LandingState::Hovering, LandingGuard::Timeout) &&
                  fsm::has_row(kLandingTable, LandingState::Descending, LandingGuard::Timeout) &&
                  fsm::has_row(kLandingTable, LandingState::Ascending, LandingGuard::Timeout) &&
                  fsm::has_row(kLandingTable, LandingState::Compensation, LandingGuard::Timeout) &&
                  fsm::has_row(kLandingTable, LandingState::Landing, LandingGuard::Timeout),
              "every non-terminal state has an exit on a time-out: no silent stall");
static_assert(fsm::reachable<LandingState, LandingGuard, kLandingTable.size(), kLandingStateCount>(
                  kLandingTable, LandingState::Rendezvous, LandingState::Landed),
              "Landed is reachable from Rendezvous");

/// Is this row a retry (counted against max_retries)?
[[nodiscard]] constexpr bool is_retry(const LandingTransition& row) noexcept {
  return row.to == LandingState::Ascending &&
         (row.from == LandingState::Tracking || row.from == LandingState::Compensation ||
          row.from == LandingState::Landing) &&
         (row.guard == LandingGuard::PadLost || row.guard == LandingGuard::Timeout);
}

/// Every retry row is preceded, in its state, by the row that aborts instead
/// when no retry is left: retries can never exceed max_retries.
[[nodiscard]] constexpr bool retries_are_bounded() noexcept {
  for (std::size_t i = 0; i < kLandingTable.size(); ++i) {
    if (!is_retry(kLandingTable[i])) continue;
    const LandingGuard guard_first = kLandingTable[i].guard == LandingGuard::PadLost
                                         ? LandingGuard::PadLostNoRetriesLeft
                                         : LandingGuard::TimeoutNoRetriesLeft;
    bool guarded = false;
    for (std::size_t j = 0; j < i; ++j) {
      guarded = guarded || (kLandingTable[j].from == kLandingTable[i].from && kLandingTable[j].guard == guard_first &&
                            kLandingTable[j].to == LandingState::Aborted);
    }
    if (!guarded) return false;
  }
  return true;
}
static_assert(retries_are_bounded(), "a retry row is not preceded by its no-retries-left abort row");

/// Landing is entered only by TouchdownReady.
[[nodiscard]] constexpr bool landing_only_on_touchdown_ready() noexcept {
  for (const auto& row : kLandingTable) {
    if (row.to == LandingState::Landing && row.guard != LandingGuard::TouchdownReady) return false;
  }
  return true;
}
static_assert(landing_only_on_touchdown_ready(), "Landing must be guarded by TouchdownReady alone");

/// One transition taken: {t, from, to, reason} plus a number that makes the
/// reason concrete (tags seen, height, error...; NaN when there is none).
struct LandingEvent {
  double t = 0.0;
  LandingState from = LandingState::Rendezvous;
  LandingState to = LandingState::Rendezvous;
  LandingGuard reason = LandingGuard::Timeout;
  double value = std::numeric_limits<double>::quiet_NaN();
};

/// The number that makes a guard's reason concrete, taken from the snapshot.
[[nodiscard]] inline double reason_value(LandingGuard g, const LandingSnapshot& s) noexcept {
  switch (g) {
    case LandingGuard::PadSeen:
    case LandingGuard::VisionBackPlaced:
    case LandingGuard::VisionBackUnplaced: return static_cast<double>(s.tags_seen);
    case LandingGuard::NearVessel: return s.vessel_distance_m;
    case LandingGuard::VisionStale: return s.vision_age_s;
    case LandingGuard::Placed: return s.placement_error_m;
    case LandingGuard::ReadyToCompensate:
    case LandingGuard::CentredHigh:
    case LandingGuard::LostLow:
    case LandingGuard::AtTrackingHeight:
    case LandingGuard::TouchdownReady: return s.height_m;
    case LandingGuard::NotCentred:
    case LandingGuard::PadLost:
    case LandingGuard::PadLostNoRetriesLeft: return s.horizontal_error_m;
    case LandingGuard::TouchdownConfirmed: return s.contact_s;
    case LandingGuard::Timeout:
    case LandingGuard::TimeoutNoRetriesLeft: return s.time_in_state_s;
    case LandingGuard::PadNotFound:
    case LandingGuard::ReachedSearchHeight:
    case LandingGuard::SearchExhausted: return std::numeric_limits<double>::quiet_NaN();
  }
  return std::numeric_limits<double>::quiet_NaN();
}

/// Formats an event's reason, e.g. "pad seen: 6 tags", into `buf` (always
/// NUL-terminated). Returns buf.
inline const char* describe_reason(const LandingEvent& e, char* buf, std::size_t n) noexcept {
  if (n == 0) return buf;
  const char* name = to_string(e.reason);
  if (!std::isfinite(e.value)) {
    std::snprintf(buf, n, "%s", name);
    return buf;
  }
  switch (e.reason) {
    case LandingGuard::PadSeen:
    case LandingGuard::VisionBackPlaced:
    case LandingGuard::VisionBackUnplaced: std::snprintf(buf, n, "%s: %d tags", name, static_cast<int>(e.value)); break;
    case LandingGuard::VisionStale:
    case LandingGuard::TouchdownConfirmed:
    case LandingGuard::Timeout:
    case LandingGuard::TimeoutNoRetriesLeft: std::snprintf(buf, n, "%s: %.1f s", name, e.value); break;
    case LandingGuard::ReadyToCompensate:
    case LandingGuard::CentredHigh:
    case LandingGuard::LostLow:
    case LandingGuard::AtTrackingHeight:
    case LandingGuard::TouchdownReady: std::snprintf(buf, n, "%s: height %.2f m", name, e.value); break;
    default: std::snprintf(buf, n, "%s: %.2f m", name, e.value); break;
  }
  return buf;
}

namespace detail {
/// Appends `text` to the NUL-terminated `buf` of capacity n, truncating.
inline void append_text(char* buf, std::size_t n, std::size_t& used, const char* text) noexcept {
  for (; *text != '\0' && used + 1 < n; ++text) buf[used++] = *text;
  buf[used] = '\0';
}
}  // namespace detail

/// What a state is waiting for, in words (the guards of its rows, in order).
/// Writes into buf (NUL-terminated, truncated to n) and returns it. No silent
/// stall: a host can show this at any time.
template <std::size_t N = kLandingTable.size()>
inline const char* waiting_for(LandingState s, char* buf, std::size_t n,
                               const std::array<LandingTransition, N>& table = kLandingTable) noexcept {
  if (n == 0) return buf;
  std::size_t used = 0;
  buf[0] = '\0';
  bool first = true;
  for (const auto& row : table) {
    if (row.from != s) continue;
    if (!first) detail::append_text(buf, n, used, "; ");
    detail::append_text(buf, n, used, to_string(row.guard));
    detail::append_text(buf, n, used, " -> ");
    detail::append_text(buf, n, used, to_string(row.to));
    first = false;
  }
  if (first) {
    detail::append_text(buf, n, used, "nothing: ");
    detail::append_text(buf, n, used, to_string(s));
    detail::append_text(buf, n, used, " is terminal");
  }
  return buf;
}

}  // namespace deckland
