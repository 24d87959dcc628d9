// deckland/estimation/heave_filter.hpp — relative vertical motion of vehicle and deck (paper Sec. 3.1, 3.3).
//
// Sign conventions (NED world, z down; SI units):
//   d_m          vertical distance from the range sensor down to the deck, > 0 when the deck is below.
//   v_rel_z_mps  v_vehicle_z - v_deck_z (NED): the paper's v_{r,z}; > 0 when the vehicle closes on the
//                deck. d_dot = -v_rel_z.
//   a_deck_z     the deck's vertical acceleration (NED, down positive) plus whatever vehicle acceleration
//                the inputs did not report (see predict()).
//   Deck vertical velocity by Eq. 6: v_deck_z = v_vehicle_z - v_rel_z (deck_velocity_z()).
//   Time stamps are TimeS (double seconds) from one monotonic clock; every other quantity is Scalar.
//   A finite stamp far ahead is taken as a long gap and every later, earlier stamp is then out of
//   order: after a host clock jump, call reset().
//
// Model. State x = [d, v_rel_z, a_deck_z, j_deck_z], continuous time:
//   d'        = -v_rel_z
//   v_rel_z'  =  a_vehicle_z - a_deck_z + w_v      w_v: noise of the reported vehicle acceleration
//   a_deck_z' = -a_deck_z / tau + w_a              Singer model (DeckAccelModel::Singer, the default):
//                                                  a first-order Gauss-Markov deck acceleration with
//                                                  stationary sd sigma_a, PSD 2 sigma_a^2 / tau; j_deck_z = 0
// or, DeckAccelModel::SecondOrder, a band-limited acceleration (a second-order low-pass of white noise):
//   a_deck_z' = j_deck_z
//   j_deck_z' = -w0^2 a_deck_z - 2 zeta w0 j_deck_z + w_j    PSD 4 zeta w0^3 sigma_a^2 (stationary sd sigma_a)
// The Singer spectrum is flat to 1/(2 pi tau) and falls only as 1/f^2 beyond; wave-driven deck motion has
// almost no acceleration above the wave band (the simulated catamaran: none above 1 Hz at sea states 3-4),
// which the second-order model knows. On a band-limited synthetic deck it has 20 % less acceleration
// error and 14 % less velocity error than the Singer state with the same sd (the unit test
// SecondOrderModelFollowsABandLimitedDeckAccelerationBetter). LandingParams keeps Singer: in the closed
// loop the second-order model lowered the touchdown speeds at sea states 2-3 but missed more pads at
// sea state 4 (README, "The second-order deck acceleration model").
// The paper's filter is a "basic Kalman filter" on [d, v_rel] (a constant-velocity model). The third
// state lets the filter follow a heaving deck: wave heave is smooth, its acceleration is correlated
// over a fraction of the wave period, and a constant-velocity model pays for every change of deck
// acceleration with lag. The vehicle's own acceleration enters as a known input, so heave
// compensation manoeuvres do not look like deck motion. Measured on the synthetic sea
// (0.3 m significant height, 4-6 s periods, 30 Hz, 1 cm noise, 2 % spikes, 5 % dropouts; see
// tests/estimation/heave_filter_test.cpp): relative-velocity RMSE 0.029-0.031 m/s with the defaults,
// against 0.032-0.035 m/s for the best-tuned constant-velocity filter; with the vehicle oscillating
// (0.95 m/s^2 peak) it is 0.020 m/s with the acceleration input and 0.14 m/s without. A deck-oscillator
// state pair did better only when the vehicle acceleration was exact and the sea matched its tuned
// period, and innovation-based noise adaptation was fooled by range-noise mismatch; neither was kept.
// Tuning: deck_accel_sd_mps2 ~ (Hs / 4) (2 pi / Tp)^2 for the expected sea.
//
// Discretisation is exact for the transition matrix and the input (Singer: closed form with expm1-based
// phi functions, series for small arguments) and uses 3-point Gauss-Legendre quadrature for the
// process-noise integral (positive semi-definite by construction); the second-order model's transition
// and process noise are both exact, by Van Loan's matrix exponential (core/matrix_exp.hpp). Steps longer
// than 0.25 s are split.
//
// Measurements (each a scalar observation of d, so the innovation is an explicit 1x1 solve):
//   update_range   ultrasonic reading; vertical distance = range * cos(tilt) (narrow beam) or the range
//                  itself (wide-beam sonar: the first echo is the foot of the perpendicular), per
//                  Params::range_tilt_model; gated by NIS; dead zone, max range, tilt limit.
//   update_vision  the vision-derived vertical distance with its sd; used when the range sensor has no
//                  fresh trusted reading (the paper uses the ultrasonic alone below its trusted range).
// Updates use the Joseph form and keep P exactly symmetric. Every input is checked for finiteness;
// every call returns a Status and leaves the filter unchanged when the input is unusable.
//
// Real-time: noexcept, fixed-size Eigen only, no allocation, no exceptions, bounded loops.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "deckland/core/covariance.hpp"
#include "deckland/core/frames.hpp"
#include "deckland/core/matrix_exp.hpp"
#include "deckland/core/status.hpp"
#include "deckland/core/time.hpp"
#include "deckland/core/types.hpp"

namespace deckland {

/// Deck vertical velocity from the vehicle's and the relative one, Eq. 6: v_{l,z} = v_{q,z} - v_{r,z}
/// (NED, m/s). Finite in, finite out.
template <typename Scalar>
[[nodiscard]] constexpr Scalar deck_velocity_z(Scalar v_vehicle_z_mps, Scalar v_rel_z_mps) noexcept {
  return v_vehicle_z_mps - v_rel_z_mps;
}

/// The model of the deck's vertical acceleration (the filter's third state, and for SecondOrder a fourth).
enum class DeckAccelModel : std::uint8_t {
  Singer,       ///< first-order Gauss-Markov: a' = -a / tau + w (sd deck_accel_sd_mps2, deck_accel_tau_s)
  SecondOrder,  ///< second-order low-pass: a'' = -w0^2 a - 2 zeta w0 a' + w (sd deck_accel_sd_mps2,
                ///< natural frequency deck_accel_freq_hz, damping deck_accel_damping); a band-limited
                ///< acceleration, as wave-driven deck motion is (no power far above the wave band)
};

/// How the range reading relates to the vertical distance when the vehicle is tilted.
enum class RangeTiltModel : std::uint8_t {
  Boresight,    ///< narrow beam (lidar-like): the reading is along the sensor axis, d = range * cos(tilt)
  NearestEcho,  ///< wide-beam sonar: the first echo is the foot of the perpendicular, d = range
};

template <typename Scalar_ = double>
struct HeaveFilterParams {
  using Scalar = Scalar_;

  // --- range sensor (paper Sec. 3.1: ultrasonic at 30 Hz, precise and reliable under 0.75 m)
  Scalar range_sd_m = Scalar(0.01);               ///< m, noise sd of a reading up to the trusted range
  Scalar range_sd_growth_beyond_trusted = Scalar(0.03);  ///< m of sd per m of range beyond the trusted range
  Scalar range_dead_zone_m = Scalar(0.2);         ///< m, readings at or under this are InDeadZone (a MaxBotix
                                                  ///< sensor reports its floor value for anything closer)
  Scalar range_trusted_max_m = Scalar(0.75);      ///< m, the paper's trusted range
  Scalar range_max_m = Scalar(4.0);               ///< m, readings beyond are OutOfRange
  bool range_use_beyond_trusted = true;           ///< readings in (trusted, max] used with the grown sd (else OutOfRange)
  Scalar range_max_tilt_rad = Scalar(0.35);       ///< rad, |tilt| above this is TiltTooLarge (~20 deg)
  RangeTiltModel range_tilt_model = RangeTiltModel::Boresight;  ///< see RangeTiltModel (sim::UltrasonicSensor, a
                                                                ///< MaxBotix-like sonar, reads as NearestEcho)

  // --- gating and recovery
  Scalar gate_nis = Scalar(16);                   ///< NIS threshold, chi-square 1 dof (16: 4 sd, p = 6.3e-5)
  int reinit_after_rejections = 5;                ///< consecutive consistent rejections that re-initialise (>= 1)
  /// m, m/s and sds: a rejection counts toward re-initialisation only if it is within
  /// reinit_consistency_m + reinit_consistency_rate_mps * dt + reinit_consistency_sd * sqrt(R1 + R2) of the
  /// previous rejected one of its source (dt seconds before; R1, R2 the two readings' variances), else the
  /// run restarts. The rate and the noise allow for a deck moving under the vehicle and for the far
  /// ultrasonic readings' own noise (sd ~5 cm at 2 m: two such readings differ by more than 0.1 m one
  /// time in six, and a fixed 0.1 m kept a diverged filter from restarting on readings that agreed).
  Scalar reinit_consistency_m = Scalar(0.1);
  Scalar reinit_consistency_rate_mps = Scalar(1.0);
  Scalar reinit_consistency_sd = Scalar(3.0);
  /// s: a gate rejection of one source (range or vision) re-initialises at once on its reading when the
  /// other source was rejected within this long, on the same side of the estimate and consistent with it
  /// (the tolerance above): two independent sensors agree and the filter is wrong (it dead-reckoned a
  /// wrong velocity through a gap). 0: off.
  TimeS reinit_cross_source_s = 0.3;
  /// m and m/s: a range reading further than range_jump_m + range_jump_rate_mps * dt from the previous
  /// reading that reached the filter (accepted or not, dt seconds before) is a jump: GateRejected, not
  /// fused. A spike burst (wet deck, spray: uniformly random echoes) puts some readings inside the NIS
  /// gate of a filter that has not fused for a while; a real change is seen by two readings in a row.
  /// The first reading after a jump is lost, a run of consistent ones goes to the gate (and to the
  /// re-initialisation). The rate covers a vehicle closing on a heaving deck at 30 Hz (about 1.5 m/s
  /// relative at most: 0.05 m per reading, half of range_jump_m). 0: off (the paper).
  Scalar range_jump_m = Scalar(0.1);
  Scalar range_jump_rate_mps = Scalar(1.0);
  /// The jump tolerance also grows by this many sds of the two readings' difference, counting the noise
  /// beyond the trusted range only (range_sd_growth_beyond_trusted): inside it nothing changes, beyond it
  /// two readings of a steady distance differ by 11 cm sd at 3 m, and a fixed 0.1 m refused 21 % of them.
  /// (No effect with the check off, range_jump_m = 0.)
  Scalar range_jump_sd = Scalar(3);
  /// NIS above which a range reading inside the gate is fused only when the reading before it (the last
  /// one that reached the filter, at most range_confirm_window_s older) confirms it: their difference
  /// within range_confirm_sd sds of the change the relative velocity predicts over their interval (the sd
  /// from both readings' noise and the velocity's variance). The NIS gate measures a reading against the
  /// estimate, whose distance variance grows through a gap; the difference of consecutive readings needs
  /// only the velocity. In the faults campaign (spike and dropout bursts) a wrong echo a few centimetres
  /// off, after 0.1-0.2 s without a reading, passed range_jump_m and the widened gate: fused, it moved
  /// the distance 8 cm and the relative velocity 0.6 m/s, the true readings after it failed the gate,
  /// and the vehicle followed a deck "falling" at 1.4 m/s into the real one (4 of the 15 unsafe landings
  /// in 10,000). An unconfirmed reading is GateRejected (a rejection like any other); the next one,
  /// compared with it, is fused if it agrees with the estimate or with it. Costs one reading (33 ms) on
  /// a real change whose NIS exceeds range_confirm_nis after a gap. 0: off.
  Scalar range_confirm_nis = Scalar(9);
  Scalar range_confirm_sd = Scalar(5);
  TimeS range_confirm_window_s = 0.1;  ///< s, a reading older than this confirms nothing (3 readings at 30 Hz;
                                       ///< keep it above one reading period: at 10 Hz, 0.1 s confirms none)
  /// s: for this long after a range reading is fused, and until anything else is, the filter also
  /// carries its state without that reading (propagated alongside, with the same inputs). A range
  /// reading the gate then refuses, that this state lets through (gate_nis) and that it explains
  /// better than it explained the fused one (NIS + ln S smaller: the likelihood ratio of "the earlier
  /// reading was a wrong echo" to "this one is", with the echo's value uniform over the sensor's
  /// range), replaces it: the earlier reading is retracted and this one fused (Ok; counted in
  /// range_retracted). The gate is the one the reading would meet (range_confirm_nis included when
  /// the reading before it does not confirm it); never across a gap (the state without the reading
  /// measured more than max_gap_s before: GateRejected); the reading so fused is not retractable
  /// itself; a change of deck_accel_model drops the state without the reading. A wrong echo within a few centimetres passes the gate and the confirmation
  /// (uniform spikes land there a few times in 10,000 readings); fused, it turned the relative
  /// velocity by 0.23 m/s, the two true readings after it failed the gate, and the vehicle met a deck
  /// turning upward at 1.1 m/s (sea state 3, seed 746 of the seeds campaign; it lands now). With
  /// LandingParams::final_descent_max_lead_m, sea states 3-4 on seeds 1-1600 (19,200 landings): unsafe
  /// 11 -> 11 (a hard contact at sea state 4 flies differently into a range gap); all faults (10,000):
  /// 6 -> 7 (a landing flies differently into a roll-bar hit while backing off): even, within one
  /// landing. It costs one more propagation per predict (175 -> 238 ns per predict + update; estimate_copy()
  /// drops it). 0: off.
  TimeS range_retract_window_s = 0.15;
  TimeS max_gap_s = 1.0;                          ///< s, with no accepted measurement for longer, the state is dropped
                                                  ///< (TimeGap) and the next measurement re-initialises

  // --- process model
  TimeS accel_timeout_s = 0.1;                    ///< s, a vehicle acceleration older than this is "not available"
  Scalar accel_noise_psd = Scalar(0.001);         ///< m^2/s^3, white noise on the reported vehicle acceleration
                                                  ///< (0.1 m/s^2 sd at 100 Hz is 1e-4; the rest covers bias and lag)
  Scalar accel_unknown_psd = Scalar(0.001);       ///< m^2/s^3, used instead when no acceleration is available: the
                                                  ///< deck-acceleration state then also absorbs the vehicle's own
  Scalar deck_accel_sd_mps2 = Scalar(0.3);        ///< m/s^2, stationary sd of the deck's vertical acceleration,
                                                  ///< about (Hs / 4) (2 pi / Tp)^2: 0.12 for Hs 0.3 m at 5 s, 0.4 for
                                                  ///< Hs 1 m at 5 s. Too small lags a rough sea; too large adds noise
  Scalar deck_accel_tau_s = Scalar(1.5);          ///< s, correlation time of the deck acceleration (~0.3 wave period)
                                                  ///< (Singer only)
  DeckAccelModel deck_accel_model = DeckAccelModel::Singer;  ///< see DeckAccelModel
  Scalar deck_accel_freq_hz = Scalar(0.6);        ///< Hz, SecondOrder: natural frequency of the acceleration's
                                                  ///< low-pass (near the encounter band's upper edge)
  Scalar deck_accel_damping = Scalar(0.4);        ///< SecondOrder: its damping ratio
  Scalar max_vehicle_accel_mps2 = Scalar(100);    ///< m/s^2, a reported vehicle acceleration beyond this (~10 g: no
                                                  ///< multirotor does it) is a corrupt sample: predict() refuses it
                                                  ///< (InvalidArgument), it would only overflow the state

  // --- initialisation
  Scalar init_v_rel_sd_mps = Scalar(0.5);         ///< m/s, sd of v_rel_z at (re-)initialisation

  // --- health
  TimeS healthy_range_age_s = 0.2;                ///< s, healthy needs an accepted range reading at most this old
                                                  ///< (also: a range reading this fresh supersedes vision)
  Scalar healthy_max_sd_d_m = Scalar(0.05);       ///< m, healthy needs sd(d) under this
  Scalar healthy_max_sd_v_mps = Scalar(0.15);     ///< m/s, healthy needs sd(v_rel_z) under this

  // --- vision
  bool vision_when_range_fresh = false;           ///< fuse vision even with a fresh trusted range reading
  Scalar vision_max_distance_m = Scalar(30);      ///< m, larger vision distances are OutOfRange (tags: ~9 m)
  Scalar vision_max_sd_m = Scalar(2);             ///< m, a larger vision sd is InvalidArgument (useless, and it
                                                  ///< keeps every variance finite)

  /// nullptr when every field is fine, else the name of the first bad one. Besides finiteness and
  /// sign, the noise, time-constant and range fields have bounds far beyond any vehicle (sds in
  /// [1e-6, 10] m or [1e-6, 100] m/s, m/s^2; tau in [1e-3, 1e3] s; PSDs <= 1e3; ranges <= 100 m,
  /// vision <= 1e3 m; accelerations <= 1e3 m/s^2) so that every variance the filter forms stays finite.
  [[nodiscard]] const char* validate() const noexcept {
    const auto pos = [](auto v) { return std::isfinite(v) && v > decltype(v)(0); };
    const auto nonneg = [](auto v) { return std::isfinite(v) && v >= decltype(v)(0); };
    const auto in = [](Scalar v, Scalar lo, Scalar hi) { return std::isfinite(v) && v >= lo && v <= hi; };
    if (!in(range_sd_m, Scalar(1e-6), Scalar(10))) return "range_sd_m";
    if (!nonneg(range_sd_growth_beyond_trusted) || range_sd_growth_beyond_trusted > Scalar(10))
      return "range_sd_growth_beyond_trusted";
    if (!nonneg(range_dead_zone_m)) return "range_dead_zone_m";
    if (!pos(range_trusted_max_m) || range_trusted_max_m <= range_dead_zone_m) return "range_trusted_max_m";
    if (!pos(range_max_m) || range_max_m < range_trusted_max_m || range_max_m > Scalar(100)) return "range_max_m";
    if (!pos(range_max_tilt_rad) || range_max_tilt_rad >= Scalar(1.5)) return "range_max_tilt_rad";
    if (range_tilt_model != RangeTiltModel::Boresight && range_tilt_model != RangeTiltModel::NearestEcho)
      return "range_tilt_model";
    if (!pos(gate_nis)) return "gate_nis";
    if (reinit_after_rejections < 1) return "reinit_after_rejections";
    if (!pos(reinit_consistency_m)) return "reinit_consistency_m";
    if (!in(reinit_consistency_rate_mps, Scalar(0), Scalar(100))) return "reinit_consistency_rate_mps";
    if (!in(reinit_consistency_sd, Scalar(0), Scalar(100))) return "reinit_consistency_sd";
    if (!std::isfinite(reinit_cross_source_s) || reinit_cross_source_s < 0.0 || reinit_cross_source_s > 60.0)
      return "reinit_cross_source_s";
    if (!in(range_jump_m, Scalar(0), Scalar(100))) return "range_jump_m";
    if (!in(range_jump_rate_mps, Scalar(0), Scalar(100))) return "range_jump_rate_mps";
    if (!in(range_jump_sd, Scalar(0), Scalar(100))) return "range_jump_sd";
    if (!nonneg(range_confirm_nis)) return "range_confirm_nis";
    if (!in(range_confirm_sd, Scalar(0), Scalar(100))) return "range_confirm_sd";
    if (!std::isfinite(range_confirm_window_s) || range_confirm_window_s < 0.0 || range_confirm_window_s > 60.0)
      return "range_confirm_window_s";
    if (!std::isfinite(range_retract_window_s) || range_retract_window_s < 0.0 || range_retract_window_s > 60.0)
      return "range_retract_window_s";
    if (!pos(max_gap_s) || max_gap_s > 60.0) return "max_gap_s";  // bounds the propagation loop
    if (!nonneg(accel_timeout_s)) return "accel_timeout_s";
    if (!nonneg(accel_noise_psd) || accel_noise_psd > Scalar(1e3)) return "accel_noise_psd";
    if (!nonneg(accel_unknown_psd) || accel_unknown_psd > Scalar(1e3)) return "accel_unknown_psd";
    if (!in(deck_accel_sd_mps2, Scalar(1e-6), Scalar(100))) return "deck_accel_sd_mps2";
    if (!in(deck_accel_tau_s, Scalar(1e-3), Scalar(1e3))) return "deck_accel_tau_s";
    if (deck_accel_model != DeckAccelModel::Singer && deck_accel_model != DeckAccelModel::SecondOrder)
      return "deck_accel_model";
    if (!in(deck_accel_freq_hz, Scalar(1e-3), Scalar(10))) return "deck_accel_freq_hz";
    if (!in(deck_accel_damping, Scalar(0.05), Scalar(10))) return "deck_accel_damping";
    if (!pos(max_vehicle_accel_mps2) || max_vehicle_accel_mps2 > Scalar(1e3)) return "max_vehicle_accel_mps2";
    if (!in(init_v_rel_sd_mps, Scalar(1e-6), Scalar(100))) return "init_v_rel_sd_mps";
    if (!pos(healthy_range_age_s)) return "healthy_range_age_s";
    if (!pos(healthy_max_sd_d_m)) return "healthy_max_sd_d_m";
    if (!pos(healthy_max_sd_v_mps)) return "healthy_max_sd_v_mps";
    if (!pos(vision_max_distance_m) || vision_max_distance_m > Scalar(1e3)) return "vision_max_distance_m";
    if (!pos(vision_max_sd_m) || vision_max_sd_m > Scalar(100)) return "vision_max_sd_m";
    return nullptr;
  }
};

/// What happened to the inputs since construction or the last reset().
struct HeaveFilterCounters {
  std::uint32_t range_accepted = 0;    ///< range readings fused (Ok, Reinitialized or TimeGap)
  std::uint32_t range_rejected = 0;    ///< range readings rejected by the gate (jumps included)
  std::uint32_t range_jumps = 0;       ///< ... of which jumps from the previous reading (Params::range_jump_m)
  std::uint32_t range_unconfirmed = 0; ///< ... of which not confirmed by the previous reading (Params::range_confirm_nis)
  std::uint32_t range_retracted = 0;   ///< fused readings later retracted (Params::range_retract_window_s; also in range_accepted)
  std::uint32_t range_unusable = 0;    ///< dead zone, out of range, tilt too large
  std::uint32_t vision_accepted = 0;   ///< vision distances fused
  std::uint32_t vision_rejected = 0;   ///< vision distances rejected by the gate
  std::uint32_t vision_superseded = 0; ///< vision distances skipped because a fresh trusted range existed
  std::uint32_t reinitializations = 0; ///< restarts after N rejections or a time gap
  std::uint32_t invalid_inputs = 0;    ///< bad stamps, non-finite or out-of-domain values
};

/// Kalman filter of the vehicle-deck vertical distance and relative velocity.
///
/// Invariants: when initialized(), state() and covariance() are finite and P is exactly symmetric and
/// positive semi-definite; time() is the stamp the state refers to. A call answered with an input-check
/// status (Time*, NonFinite, InvalidArgument, InDeadZone, OutOfRange, TiltTooLarge, InvalidParams)
/// leaves the filter untouched but for its counters; GateRejected leaves it predicted to the reading's
/// stamp; TimeGap re-initialises it on the reading (updates) or drops the state (predict).
template <typename Scalar_ = double>
class HeaveFilter {
 public:
  using Scalar = Scalar_;
  using Params = HeaveFilterParams<Scalar>;
  using State = Eigen::Matrix<Scalar, 4, 1>;
  using Covariance = Eigen::Matrix<Scalar, 4, 4>;
  static_assert(std::is_floating_point<Scalar>::value, "HeaveFilter needs a floating-point Scalar");

  /// State indices.
  static constexpr int kD = 0;
  static constexpr int kVRel = 1;
  static constexpr int kADeck = 2;
  static constexpr int kJDeck = 3;  ///< the deck acceleration's rate (DeckAccelModel::SecondOrder; 0 with Singer)

  /// Invalid params are kept aside: every later call then answers InvalidParams.
  explicit HeaveFilter(const Params& params = Params()) noexcept : params_(params) {
    params_ok_ = params_.validate() == nullptr;
    reset();
  }

  /// Replaces the parameters (InvalidParams and no change when they do not validate). The state is kept,
  /// but for a change of deck_accel_model: to Singer the acceleration's rate and its covariances are
  /// zeroed; to SecondOrder the rate's variance starts at its stationary value (w0^2 sd^2, no correlation).
  [[nodiscard]] Status set_params(const Params& params) noexcept {
    if (params.validate() != nullptr) return Status::InvalidParams;
    const bool model_changed = params.deck_accel_model != params_.deck_accel_model;
    params_ = params;
    params_ok_ = true;
    if (model_changed) suspect_ = false;  // the state without the newest reading is in the old model
    if (model_changed && initialized_) {
      x_(kJDeck) = Scalar(0);
      P_.row(kJDeck).setZero();
      P_.col(kJDeck).setZero();
      if (second_order()) P_(kJDeck, kJDeck) = stationary_rate_variance();
    }
    return Status::Ok;
  }
  [[nodiscard]] const Params& params() const noexcept { return params_; }
  [[nodiscard]] bool params_ok() const noexcept { return params_ok_; }

  /// Back to "nothing known": uninitialised, no stamps, counters cleared. Params are kept.
  void reset() noexcept {
    x_.setZero();
    P_.setZero();
    initialized_ = false;
    t_ = kNaN;
    t_accel_ = kNaN;
    a_vehicle_ = Scalar(0);
    accel_valid_ = false;
    t_range_stamp_ = kNaN;
    t_vision_stamp_ = kNaN;
    t_last_meas_ = kNaN;
    t_last_range_ = kNaN;
    t_last_trusted_range_ = kNaN;
    range_run_ = RejectionRun{};
    vision_run_ = RejectionRun{};
    prev_range_m_ = std::numeric_limits<Scalar>::quiet_NaN();
    last_nis_ = Scalar(0);
    counters_ = HeaveFilterCounters{};
    suspect_ = false;
  }

  /// Propagates to `t` with the vehicle's vertical acceleration (NED, m/s^2, gravity excluded: the
  /// autopilot's estimate of d^2 z / dt^2). NaN means "not available": the model then runs with zero
  /// vehicle acceleration and Params::accel_unknown_psd instead of accel_noise_psd. Over [time(), t] the input is the
  /// mean of the previous sample (if fresh) and this one (trapezoidal rule); the sample is then held for
  /// later updates for Params::accel_timeout_s.
  /// Returns: Ok; TimeNonFinite / TimeOutOfOrder (t before time()) / TimeRepeated (same stamp as the
  /// previous predict) with nothing changed; NonFinite for an infinite acceleration, nothing changed;
  /// InvalidArgument for a finite |acceleration| > Params::max_vehicle_accel_mps2 (100 m/s^2 by
  /// default), nothing changed (the sample is not stored either); NotInitialized (sample stored,
  /// nothing propagated) before the first measurement; TimeGap when no measurement was accepted for
  /// longer than Params::max_gap_s: the state is dropped (uninitialised). The propagated state is
  /// checked before it is committed: should it not be finite, NonFinite and nothing changed — the
  /// state is never made non-finite.
  [[nodiscard]] Status predict(TimeS t, Scalar vehicle_accel_z_mps2) noexcept {
    if (!params_ok_) return Status::InvalidParams;
    const Status ts = check_stamp(t, t_accel_);
    if (ts != Status::Ok) return invalid(ts);
    if (std::isinf(vehicle_accel_z_mps2)) return invalid(Status::NonFinite);
    if (std::abs(vehicle_accel_z_mps2) > params_.max_vehicle_accel_mps2) return invalid(Status::InvalidArgument);
    const bool known = std::isfinite(vehicle_accel_z_mps2);
    if (!initialized_) {
      store_accel(t, vehicle_accel_z_mps2, known);
      return Status::NotInitialized;
    }
    if (t - t_last_meas_ > params_.max_gap_s) {
      initialized_ = false;
      store_accel(t, vehicle_accel_z_mps2, known);
      return Status::TimeGap;
    }
    const bool held = accel_fresh(t);
    Scalar u = Scalar(0);
    bool u_known = true;
    if (held && known) {
      u = Scalar(0.5) * (a_vehicle_ + vehicle_accel_z_mps2);
    } else if (known) {
      u = vehicle_accel_z_mps2;
    } else if (held) {
      u = a_vehicle_;
    } else {
      u_known = false;
    }
    if (!propagate(static_cast<Scalar>(t - t_), u, u_known)) return invalid(Status::NonFinite);
    t_ = t;
    store_accel(t, vehicle_accel_z_mps2, known);
    return Status::Ok;
  }

  /// The input checks of update_range() alone, without changing anything (not even the counters):
  /// what update_range(t, range_m, tilt_rad) would answer before predicting and gating — InvalidParams,
  /// the time statuses, NonFinite, InvalidArgument, TiltTooLarge, InDeadZone, OutOfRange — or Ok when
  /// the reading would reach the filter. A host that predicts the filter to the reading's stamp before
  /// update_range() calls this first, so that a refused reading moves nothing.
  [[nodiscard]] Status check_range(TimeS t, Scalar range_m, Scalar tilt_rad) const noexcept {
    if (!params_ok_) return Status::InvalidParams;
    const Status ts = check_stamp(t, t_range_stamp_);
    if (ts != Status::Ok) return ts;
    if (!std::isfinite(range_m) || !std::isfinite(tilt_rad)) return Status::NonFinite;
    if (range_m < Scalar(0)) return Status::InvalidArgument;
    const Scalar tilt = std::abs(tilt_rad);
    if (tilt > params_.range_max_tilt_rad) return Status::TiltTooLarge;
    if (range_m <= params_.range_dead_zone_m) return Status::InDeadZone;
    if (range_m > params_.range_max_m) return Status::OutOfRange;
    if (range_m > params_.range_trusted_max_m && !params_.range_use_beyond_trusted) return Status::OutOfRange;
    return Status::Ok;
  }

  /// Fuses one range-sensor reading taken at `t`: `range_m` as reported by the sensor, `tilt_rad` the
  /// angle between the sensor axis and the vertical (the vehicle tilt for a level deck; the incidence on
  /// the deck if the deck attitude is known). Predicts to `t` first, with the held acceleration.
  /// Returns (nothing changed unless said):
  ///   Ok              fused (or the filter initialised on it: d = reading, v_rel = 0); or fused after
  ///                   retracting the range reading fused before it (Params::range_retract_window_s)
  ///   Reinitialized   the Nth consecutive consistent rejection: the filter restarted on the reading,
  ///                   keeping v_rel, a_deck and its rate but resetting their variances (the vehicle
  ///                   really jumped);
  ///                   or a rejection the other source's recent one agrees with (reinit_cross_source_s):
  ///                   restarted on the reading with v_rel = a_deck = 0 (and its rate)
  ///   TimeGap         no measurement for longer than max_gap_s: the filter restarted on the reading
  ///   GateRejected    NIS above gate_nis; or above range_confirm_nis and not confirmed by the previous
  ///                   reading (counted as range_unconfirmed; it counts toward re-initialisation as a
  ///                   gate rejection does); or a jump from the previous reading (Params::range_jump_m;
  ///                   not gated, not counted toward re-initialisation): not fused, the filter is left
  ///                   predicted to t
  ///   InDeadZone      range <= range_dead_zone_m
  ///   OutOfRange      range > range_max_m, or beyond the trusted range with range_use_beyond_trusted off
  ///   TiltTooLarge    |tilt| > range_max_tilt_rad
  ///   InvalidArgument range < 0;  NonFinite: range or tilt NaN/Inf
  ///   TimeNonFinite / TimeOutOfOrder (t before time()) / TimeRepeated (same stamp as the last reading)
  [[nodiscard]] Status update_range(TimeS t, Scalar range_m, Scalar tilt_rad) noexcept {
    const Status cs = check_range(t, range_m, tilt_rad);
    if (cs == Status::InvalidParams) return cs;
    if (cs == Status::TiltTooLarge || cs == Status::InDeadZone || cs == Status::OutOfRange) return unusable(cs);
    if (cs != Status::Ok) return invalid(cs);
    const Scalar tilt = std::abs(tilt_rad);
    const bool trusted = range_m <= params_.range_trusted_max_m;
    const bool jump = is_jump(t, range_m);
    // (only asked when it is on and the reading is no jump: a jump is refused before the gate)
    const bool confirmed = !jump && params_.range_confirm_nis > Scalar(0) && confirms(t, range_m);
    prev_range_m_ = range_m;
    if (jump) {
      t_range_stamp_ = t;
      ++counters_.range_rejected;
      ++counters_.range_jumps;
      // like a gate rejection, the filter is left predicted to t (nothing else changes)
      if (initialized_ && !(t - t_last_meas_ > params_.max_gap_s)) static_cast<void>(propagate_to(t));
      return Status::GateRejected;
    }

    const Scalar c = params_.range_tilt_model == RangeTiltModel::Boresight ? std::cos(tilt) : Scalar(1);
    const Scalar sd = (params_.range_sd_m + far_sd(range_m)) * c;
    const Scalar confirm_nis = confirmed || !(params_.range_confirm_nis > Scalar(0))
                                   ? std::numeric_limits<Scalar>::infinity()
                                   : params_.range_confirm_nis;
    // (a retractable reading's window expires in propagate(), which fuse() runs first)
    const Status s0 = fuse(t, range_m * c, sd * sd, range_run_, confirm_nis);
    const Status s = s0 == Status::GateRejected ? retract_for(t, range_m * c, sd * sd, confirm_nis) : s0;
    if (s == Status::GateRejected && !(last_nis_ > params_.gate_nis)) ++counters_.range_unconfirmed;
    t_range_stamp_ = t;
    if (accepted(s) || s == Status::TimeGap) {
      ++counters_.range_accepted;
      t_last_range_ = t;
      if (trusted) t_last_trusted_range_ = t;
    } else if (s == Status::GateRejected) {
      ++counters_.range_rejected;
    }
    return s;
  }

  /// Fuses the vision-derived vertical distance vehicle-to-deck (m, > 0) with its sd (m, > 0), stamped
  /// at `t` (latency already compensated by the caller). Unless Params::vision_when_range_fresh, it is
  /// not fused while a trusted range reading was accepted within healthy_range_age_s (the paper uses
  /// the ultrasonic alone there): OutOfRange, meaning "inside the range sensor's trusted range, where
  /// the range sensor supersedes vision", nothing changed.
  /// Other returns as update_range (Ok, Reinitialized, TimeGap, GateRejected, NonFinite,
  /// InvalidArgument for distance <= 0, sd <= 0 or sd > vision_max_sd_m, OutOfRange for a distance
  /// beyond vision_max_distance_m, the time statuses; TimeRepeated against the last vision stamp).
  [[nodiscard]] Status update_vision(TimeS t, Scalar vertical_distance_m, Scalar sd_m) noexcept {
    const Status cs = check_vision_input(t, vertical_distance_m, sd_m);
    if (cs == Status::InvalidParams) return cs;
    if (cs != Status::Ok) return invalid(cs);
    if (superseded_by_range(t)) {
      ++counters_.vision_superseded;
      return Status::OutOfRange;
    }
    const Status s = fuse(t, vertical_distance_m, sd_m * sd_m, vision_run_);
    t_vision_stamp_ = t;
    if (accepted(s) || s == Status::TimeGap) {
      ++counters_.vision_accepted;
    } else if (s == Status::GateRejected) {
      ++counters_.vision_rejected;
    }
    return s;
  }

  /// The checks of update_vision() alone, without changing anything (not even the counters): what
  /// update_vision(t, vertical_distance_m, sd_m) would answer before predicting and gating —
  /// InvalidParams, the time statuses, NonFinite, InvalidArgument, OutOfRange (beyond
  /// vision_max_distance_m, or superseded by a fresh trusted range reading) — or Ok when the distance
  /// would reach the filter. Like check_range(): a host that predicts to the stamp first calls this.
  [[nodiscard]] Status check_vision(TimeS t, Scalar vertical_distance_m, Scalar sd_m) const noexcept {
    const Status cs = check_vision_input(t, vertical_distance_m, sd_m);
    if (cs != Status::Ok) return cs;
    return superseded_by_range(t) ? Status::OutOfRange : Status::Ok;
  }

  /// The checks of the value alone (check_vision() without the supersession): InvalidParams, the
  /// time statuses, NonFinite, InvalidArgument, OutOfRange beyond vision_max_distance_m, or Ok.
  [[nodiscard]] Status check_vision_input(TimeS t, Scalar vertical_distance_m, Scalar sd_m) const noexcept {
    if (!params_ok_) return Status::InvalidParams;
    const Status ts = check_stamp(t, t_vision_stamp_);
    if (ts != Status::Ok) return ts;
    if (!std::isfinite(vertical_distance_m) || !std::isfinite(sd_m)) return Status::NonFinite;
    if (!(vertical_distance_m > Scalar(0)) || !(sd_m > Scalar(0)) || sd_m > params_.vision_max_sd_m)
      return Status::InvalidArgument;
    if (vertical_distance_m > params_.vision_max_distance_m) return Status::OutOfRange;
    return Status::Ok;
  }

  /// Would a valid vision distance at `t` be superseded (OutOfRange) by a fresh trusted range reading?
  [[nodiscard]] bool superseded_by_range(TimeS t) const noexcept {
    return !params_.vision_when_range_fresh && range_fresh(t);
  }

  /// A copy to predict and read estimates from (a host that keeps the filter at its last measurement
  /// and wants the estimate now): the same state, without the retractable reading's second state
  /// (Params::range_retract_window_s), which a copy that is only predicted never uses, so that each
  /// predict() of it costs one propagation instead of two.
  [[nodiscard]] HeaveFilter estimate_copy() const noexcept {
    HeaveFilter c = *this;
    c.suspect_ = false;
    return c;
  }

  // ------------------------------------------------------------------ accessors
  [[nodiscard]] bool initialized() const noexcept { return initialized_; }
  /// [d, v_rel_z, a_deck_z, its rate] at time() (zero before initialisation; the rate is 0 with the Singer
  /// model).
  [[nodiscard]] const State& state() const noexcept { return x_; }
  /// Covariance of state() (zero before initialisation).
  [[nodiscard]] const Covariance& covariance() const noexcept { return P_; }
  /// m, vertical distance sensor-to-deck (> 0: deck below).
  [[nodiscard]] Scalar d_m() const noexcept { return x_(kD); }
  /// m/s, v_vehicle_z - v_deck_z (NED), > 0 closing. The paper's v_{r,z}.
  [[nodiscard]] Scalar v_rel_z_mps() const noexcept { return x_(kVRel); }
  /// m/s^2, deck vertical acceleration (NED) plus unreported vehicle acceleration.
  [[nodiscard]] Scalar a_deck_z_mps2() const noexcept { return x_(kADeck); }
  [[nodiscard]] Scalar sd_d_m() const noexcept { return std::sqrt(std::max(P_(kD, kD), Scalar(0))); }
  [[nodiscard]] Scalar sd_v_rel_z_mps() const noexcept { return std::sqrt(std::max(P_(kVRel, kVRel), Scalar(0))); }
  /// Deck vertical velocity (NED, m/s) by Eq. 6 from the vehicle's (NED, m/s).
  [[nodiscard]] Scalar deck_velocity_z(Scalar v_vehicle_z_mps) const noexcept {
    return ::deckland::deck_velocity_z(v_vehicle_z_mps, v_rel_z_mps());
  }
  /// Stamp the state refers to (NaN before any call was accepted).
  [[nodiscard]] TimeS time() const noexcept { return t_; }
  /// Stamp of the last measurement (range or vision) the filter used; NaN if none.
  [[nodiscard]] TimeS last_accepted_time() const noexcept { return t_last_meas_; }
  /// Stamp of the last range reading the filter used; NaN if none.
  [[nodiscard]] TimeS last_range_time() const noexcept { return t_last_range_; }
  /// Current run of consecutive consistent gate rejections of range readings.
  [[nodiscard]] int consecutive_rejections() const noexcept { return range_run_.count; }
  /// Same for vision distances.
  [[nodiscard]] int consecutive_vision_rejections() const noexcept { return vision_run_.count; }
  /// NIS of the last gated measurement (0 before any).
  [[nodiscard]] Scalar last_nis() const noexcept { return last_nis_; }
  [[nodiscard]] const HeaveFilterCounters& counters() const noexcept { return counters_; }

  /// True when the estimate can drive heave compensation at `t`: initialised, a range reading accepted
  /// within Params::healthy_range_age_s before `t` (not after it), and sd(d), sd(v_rel) under their limits.
  [[nodiscard]] bool healthy(TimeS t) const noexcept {
    if (!params_ok_ || !initialized_ || !std::isfinite(t) || std::isnan(t_last_range_)) return false;
    const TimeS age = t - t_last_range_;
    if (!(age >= 0.0 && age <= params_.healthy_range_age_s)) return false;
    return P_(kD, kD) <= params_.healthy_max_sd_d_m * params_.healthy_max_sd_d_m &&
           P_(kVRel, kVRel) <= params_.healthy_max_sd_v_mps * params_.healthy_max_sd_v_mps;
  }

 private:
  static constexpr TimeS kNaN = std::numeric_limits<TimeS>::quiet_NaN();
  static constexpr TimeS kMaxSubstepS = 0.25;

  struct RejectionRun {
    int count = 0;
    Scalar last_z = Scalar(0);
    Scalar last_R = Scalar(0);
    Scalar last_y = Scalar(0);  ///< its innovation (the side of the estimate it fell on)
    TimeS last_t = std::numeric_limits<TimeS>::quiet_NaN();
  };

  /// Is a rejected reading z (variance R) at t consistent with a run's last rejected one?
  [[nodiscard]] bool consistent(const RejectionRun& run, TimeS t, Scalar z, Scalar R) const noexcept {
    const Scalar dt = std::isnan(run.last_t) ? Scalar(0) : static_cast<Scalar>(std::max(0.0, t - run.last_t));
    const Scalar tol = params_.reinit_consistency_m + params_.reinit_consistency_rate_mps * dt +
                       params_.reinit_consistency_sd * std::sqrt(R + run.last_R);
    return std::abs(z - run.last_z) <= tol;
  }

  /// A usable reading at t further than range_jump_m + range_jump_rate_mps * dt (+ range_jump_sd sds of
  /// the two readings' noise beyond the trusted range) from the previous usable one (stamped
  /// t_range_stamp_), when the check is on.
  [[nodiscard]] bool is_jump(TimeS t, Scalar range_m) const noexcept {
    if (!(params_.range_jump_m > Scalar(0)) || std::isnan(prev_range_m_) || std::isnan(t_range_stamp_)) return false;
    const Scalar g0 = far_sd(prev_range_m_), g1 = far_sd(range_m);
    const Scalar tol = params_.range_jump_m + params_.range_jump_rate_mps * static_cast<Scalar>(t - t_range_stamp_) +
                       params_.range_jump_sd * std::sqrt(g0 * g0 + g1 * g1);
    return !(std::abs(range_m - prev_range_m_) <= tol);
  }
  /// Does the previous usable reading (stamped t_range_stamp_) confirm a reading range_m at t: their
  /// difference within range_confirm_sd sds of -v_rel dt (the sd from both readings' noise and v_rel's
  /// variance)? False with no previous reading or no state.
  [[nodiscard]] bool confirms(TimeS t, Scalar range_m) const noexcept {
    if (!initialized_ || std::isnan(prev_range_m_) || std::isnan(t_range_stamp_)) return false;
    if (!(t - t_range_stamp_ <= params_.range_confirm_window_s)) return false;
    const Scalar dt = static_cast<Scalar>(t - t_range_stamp_);
    const Scalar s0 = params_.range_sd_m + far_sd(prev_range_m_), s1 = params_.range_sd_m + far_sd(range_m);
    const Scalar var = s0 * s0 + s1 * s1 + P_(kVRel, kVRel) * dt * dt;
    const Scalar e = range_m - prev_range_m_ + x_(kVRel) * dt;
    return e * e <= params_.range_confirm_sd * params_.range_confirm_sd * var;
  }
  /// The part of a reading's noise sd that grows beyond the trusted range (0 inside it).
  [[nodiscard]] Scalar far_sd(Scalar range_m) const noexcept {
    return params_.range_sd_growth_beyond_trusted * std::max(range_m - params_.range_trusted_max_m, Scalar(0));
  }
  Status invalid(Status s) noexcept {
    ++counters_.invalid_inputs;
    return s;
  }
  Status unusable(Status s) noexcept {
    ++counters_.range_unusable;
    return s;
  }

  /// Stamp checks shared by every input: finite, not before the filter's time, not the same stamp as
  /// the previous input of the same source. (A measurement at exactly time(), after a predict() to
  /// that stamp, is fine.)
  Status check_stamp(TimeS t, TimeS t_last_same_source) const noexcept {
    const Status s = check_stamp_order(t, t_last_same_source);
    if (s != Status::Ok) return s;
    if (t < t_) return Status::TimeOutOfOrder;  // false while t_ is NaN
    return Status::Ok;
  }

  void store_accel(TimeS t, Scalar a, bool known) noexcept {
    t_accel_ = t;
    a_vehicle_ = known ? a : Scalar(0);
    accel_valid_ = known;
    if (!initialized_) t_ = t;
  }
  [[nodiscard]] bool accel_fresh(TimeS t) const noexcept {
    return accel_valid_ && t - t_accel_ <= params_.accel_timeout_s;
  }
  [[nodiscard]] bool range_fresh(TimeS t) const noexcept {
    return initialized_ && !std::isnan(t_last_trusted_range_) &&
           t - t_last_trusted_range_ <= params_.healthy_range_age_s;
  }

  /// Gate, fuse or restart on a scalar measurement z of d with variance R at t.
  Status fuse(TimeS t, Scalar z, Scalar R, RejectionRun& run,
              Scalar gate_unconfirmed = std::numeric_limits<Scalar>::infinity()) noexcept {
    if (!initialized_) {
      initialize(t, z, R);
      run = RejectionRun{};
      return Status::Ok;
    }
    if (t - t_last_meas_ > params_.max_gap_s) {
      initialize(t, z, R);
      run = RejectionRun{};
      ++counters_.reinitializations;
      return Status::TimeGap;
    }
    if (!propagate_to(t)) return Status::NonFinite;  // defensive: cannot happen with bounded inputs; nothing changed

    const Scalar S = P_(kD, kD) + R;  // H = [1 0 0 0]: the innovation covariance is one number
    const Scalar y = z - x_(kD);
    if (!std::isfinite(S) || !(S > Scalar(0)) || !std::isfinite(y)) {  // defensive: cannot happen with valid P
      initialized_ = false;
      x_.setZero();
      P_.setZero();
      return Status::NonFinite;
    }
    const Scalar nis = y * y / S;
    last_nis_ = nis;
    if (nis > params_.gate_nis || nis > gate_unconfirmed) {
      if (run.count > 0 && !consistent(run, t, z, R)) {
        run.count = 1;
      } else {
        ++run.count;
      }
      run.last_z = z;
      run.last_R = R;
      run.last_y = y;
      run.last_t = t;
      // the other source's latest rejection, recent, on the same side and consistent with this one
      RejectionRun& other = &run == &range_run_ ? vision_run_ : range_run_;
      const bool cross = params_.reinit_cross_source_s > 0.0 && other.count > 0 &&  // count > 0: last_t is set
                         t - other.last_t <= params_.reinit_cross_source_s && (other.last_y > Scalar(0)) == (y > Scalar(0)) &&
                         consistent(other, t, z, R);
      if (run.count >= params_.reinit_after_rejections || cross) {
        // N rejections of one source: the distance jumped (the vehicle over a step, a new surface), the
        // motion states stand. Two sources against the estimate: it ran away on a wrong velocity, restart.
        if (cross) {
          initialize(t, z, R);
        } else {
          restart_on(t, z, R);
        }
        run = RejectionRun{};
        other = RejectionRun{};
        ++counters_.reinitializations;
        return Status::Reinitialized;
      }
      return Status::GateRejected;
    }
    // a range reading stays retractable for a while (Params::range_retract_window_s): the state
    // without it is kept, here already propagated to its stamp, with how well it explained the reading
    const bool suspect = &run == &range_run_ && params_.range_retract_window_s > 0.0;
    if (suspect) {
      x_alt_ = x_;
      P_alt_ = P_;
      suspect_score_ = nis + std::log(S);
      t_alt_meas_ = t_last_meas_;
      t_alt_trusted_ = t_last_trusted_range_;
    }
    // Joseph form: P = (I - K H) P (I - K H)^T + K R K^T, with H = e_d.
    const State K = P_.col(kD) / S;
    x_ += K * y;
    Covariance A = Covariance::Identity();
    A.col(kD) -= K;
    P_ = A * P_ * A.transpose() + (K * R) * K.transpose();
    deckland::symmetrize(P_);
    // defensive: a non-finite state, or a covariance whose round-off lost a variance's sign
    // (found by tests/fuzz at extreme magnitudes), drops the state
    if (!usable(x_, P_)) {
      initialized_ = false;
      x_.setZero();
      P_.setZero();
      return Status::NonFinite;
    }
    run = RejectionRun{};
    t_last_meas_ = t;
    suspect_ = suspect;
    t_suspect_ = t;
    return Status::Ok;
  }

  /// A range reading z (variance R) at t that the gate refused: if the reading fused before it is
  /// still retractable, and the state without that one lets z through the same gate (gate_nis, and
  /// gate_unconfirmed as fuse() applies it) and explains it better than it explained that reading
  /// (Params::range_retract_window_s), retract it and fuse z instead (Ok); else GateRejected, nothing
  /// changed. Not across a gap: the state without the reading must have been measured within
  /// max_gap_s (else a twin that never heard it would have restarted). The reading fused so is not
  /// retractable itself: one retraction, never a chain of them.
  Status retract_for(TimeS t, Scalar z, Scalar R, Scalar gate_unconfirmed) noexcept {
    if (!suspect_ || !(t - t_alt_meas_ <= params_.max_gap_s)) return Status::GateRejected;
    const Scalar S = P_alt_(kD, kD) + R;
    const Scalar y = z - x_alt_(kD);
    if (!std::isfinite(S) || !(S > Scalar(0)) || !std::isfinite(y)) return Status::GateRejected;
    const Scalar nis = y * y / S;  // as fuse() computes it, so that its gate agrees
    if (nis > params_.gate_nis || nis > gate_unconfirmed || !(nis + std::log(S) < suspect_score_))
      return Status::GateRejected;
    // the nested fuse() passes its gate (the very numbers checked here); like any fuse() it would still
    // drop a state whose update came out non-finite (NonFinite)
    x_ = x_alt_;
    P_ = P_alt_;
    t_last_meas_ = t_alt_meas_;
    t_last_trusted_range_ = t_alt_trusted_;
    range_run_ = RejectionRun{};
    const Status s = fuse(t, z, R, range_run_, gate_unconfirmed);
    suspect_ = false;  // (fuse() made the reading retractable: never a chain)
    if (s == Status::Ok) ++counters_.range_retracted;
    return s;
  }

  /// A state and covariance fit to keep: finite, and no variance whose round-off lost its sign.
  [[nodiscard]] static bool usable(const State& x, const Covariance& P) noexcept {
    return x.allFinite() && P.allFinite() && !(P.diagonal().array() < Scalar(0)).any();
  }

  void initialize(TimeS t, Scalar z, Scalar R) noexcept {
    x_ << z, Scalar(0), Scalar(0), Scalar(0);
    P_.setZero();
    P_(kD, kD) = R;
    P_(kVRel, kVRel) = params_.init_v_rel_sd_mps * params_.init_v_rel_sd_mps;
    P_(kADeck, kADeck) = params_.deck_accel_sd_mps2 * params_.deck_accel_sd_mps2;
    if (second_order()) P_(kJDeck, kJDeck) = stationary_rate_variance();
    initialized_ = true;
    t_ = t;
    t_last_meas_ = t;
    suspect_ = false;
  }

  /// After N consistent rejections: d from the measurement, the motion states kept (a jump of the
  /// distance does not change the velocities), every variance back to its initial value.
  void restart_on(TimeS t, Scalar z, Scalar R) noexcept {
    const Scalar v = x_(kVRel);
    const Scalar a = x_(kADeck);
    const Scalar j = x_(kJDeck);
    initialize(t, z, R);
    x_(kVRel) = v;
    x_(kADeck) = a;
    x_(kJDeck) = j;
  }

  /// phi1(x) = (1 - e^-x) / x and phi2(x) = (x - 1 + e^-x) / x^2 for x >= 0, accurate near 0.
  static void phi(Scalar x, Scalar& phi1, Scalar& phi2) noexcept {
    if (x < Scalar(0.05)) {
      const Scalar x2 = x * x;
      phi1 = Scalar(1) - x / Scalar(2) + x2 / Scalar(6) - x2 * x / Scalar(24) + x2 * x2 / Scalar(120);
      phi2 = Scalar(0.5) - x / Scalar(6) + x2 / Scalar(24) - x2 * x / Scalar(120) + x2 * x2 / Scalar(720);
    } else {
      const Scalar em1 = std::expm1(-x);  // e^-x - 1
      phi1 = -em1 / x;
      phi2 = (x + em1) / (x * x);
    }
  }

  /// Response of the state to a unit deck acceleration after s seconds: Phi(s) e_a.
  static State response_to_a(Scalar s, Scalar beta) noexcept {
    Scalar p1, p2;
    phi(beta * s, p1, p2);
    return State(s * s * p2, -s * p1, std::exp(-beta * s), Scalar(0));
  }

  /// Propagates to t (>= t_) with the held vehicle acceleration when it is fresh. False (nothing
  /// changed) when the result would not be finite.
  [[nodiscard]] bool propagate_to(TimeS t) noexcept {
    const bool held = accel_fresh(t);
    if (!propagate(static_cast<Scalar>(t - t_), held ? a_vehicle_ : Scalar(0), held)) return false;
    t_ = t;
    return true;
  }

  /// Propagates x and P by dt >= 0 with the vehicle acceleration u (ignored unless u_known).
  /// Commits only a finite result: false (x and P unchanged) otherwise.
  [[nodiscard]] bool propagate(Scalar dt, Scalar u, bool u_known) noexcept {
    if (!(dt > Scalar(0))) return true;
    const int n = std::max(1, static_cast<int>(std::ceil(static_cast<TimeS>(dt) / kMaxSubstepS)));
    const Scalar h = dt / static_cast<Scalar>(n);
    const Scalar q_v = u_known ? params_.accel_noise_psd : params_.accel_unknown_psd;
    const Scalar u_eff = u_known ? u : Scalar(0);
    // Input (exact for a constant u over the step): [-h^2/2, h, 0, 0] u (u drives v_rel alone).
    const State b(-h * h / Scalar(2) * u_eff, h * u_eff, Scalar(0), Scalar(0));
    Covariance F, Q;
    if (second_order()) {
      if (!discretize_second_order(h, q_v, F, Q)) return false;
    } else {
      discretize_singer(h, q_v, F, Q);
    }
    State x = x_;
    Covariance P = P_;
    for (int k = 0; k < n; ++k) {
      x = F * x + b;
      P = F * P * F.transpose() + Q;
      deckland::symmetrize(P);
    }
    if (!usable(x, P)) return false;
    x_ = x;
    P_ = P;
    if (suspect_ && !(t_ + static_cast<TimeS>(dt) - t_suspect_ <= params_.range_retract_window_s)) suspect_ = false;
    if (suspect_) {  // the state without the retractable reading, with the same inputs
      for (int k = 0; k < n; ++k) {
        x_alt_ = F * x_alt_ + b;
        P_alt_ = F * P_alt_ * F.transpose() + Q;
        deckland::symmetrize(P_alt_);
      }
      if (!usable(x_alt_, P_alt_)) suspect_ = false;
    }
    return true;
  }

  [[nodiscard]] bool second_order() const noexcept {
    return params_.deck_accel_model == DeckAccelModel::SecondOrder;
  }
  /// The second-order model's stationary variance of a': w0^2 sd^2.
  [[nodiscard]] Scalar stationary_rate_variance() const noexcept {
    const Scalar w0 = Scalar(2) * kPi<Scalar> * params_.deck_accel_freq_hz;
    return w0 * w0 * params_.deck_accel_sd_mps2 * params_.deck_accel_sd_mps2;
  }

  /// The Singer model over a step h: transition in closed form, process noise by quadrature. The
  /// fourth state (the acceleration's rate) is not part of this model: its row and column are zero.
  void discretize_singer(Scalar h, Scalar q_v, Covariance& F, Covariance& Q) const noexcept {
    const Scalar beta = Scalar(1) / params_.deck_accel_tau_s;
    const Scalar q_a = Scalar(2) * params_.deck_accel_sd_mps2 * params_.deck_accel_sd_mps2 * beta;
    // Transition (exact).
    const State g_h = response_to_a(h, beta);
    F = Covariance::Identity();
    F(kD, kVRel) = -h;
    F.col(kADeck) = g_h;
    F(kJDeck, kJDeck) = Scalar(0);
    // Process noise: white vehicle-acceleration noise (closed form) + deck acceleration (Gauss-Legendre).
    Q = Covariance::Zero();
    Q(kD, kD) = q_v * h * h * h / Scalar(3);
    Q(kD, kVRel) = Q(kVRel, kD) = -q_v * h * h / Scalar(2);
    Q(kVRel, kVRel) = q_v * h;
    const Scalar xi = std::sqrt(Scalar(0.6));
    const Scalar nodes[3] = {Scalar(0.5) * h * (Scalar(1) - xi), Scalar(0.5) * h, Scalar(0.5) * h * (Scalar(1) + xi)};
    const Scalar weights[3] = {Scalar(5) / Scalar(18) * h, Scalar(8) / Scalar(18) * h, Scalar(5) / Scalar(18) * h};
    for (int i = 0; i < 3; ++i) {
      const State g = response_to_a(nodes[i], beta);
      Q += (weights[i] * q_a) * (g * g.transpose());
    }
  }

  /// The second-order model over a step h, both exact (Van Loan): with the continuous model
  ///   d' = -v_rel,  v_rel' = u - a + w_v,  a' = j,  j' = -w0^2 a - 2 zeta w0 j + w_j,
  /// A its matrix and Qc = diag(0, q_v, 0, q_j) (q_j = 4 zeta w0^3 sd^2: a stationary sd of a of
  /// deck_accel_sd_mps2), exp([[-A, Qc], [0, A^T]] t) = [[., G], [0, F^T]] and Q = F G over a step t.
  /// Conditioning: the block exp(-A t) grows as e^(|A| t) and Q = F G then cancels, and Qc can be ten
  /// orders above A (sd 100 m/s^2 at 10 Hz), which would set the exponential's scaling. So Van Loan runs
  /// on a step t = h / 2^s short enough that |A t| <= 0.5, on Qc divided by its largest entry (Q is
  /// linear in Qc), and the step is then doubled s times: Q(2t) = F(t) Q(t) F(t)^T + Q(t), F(2t) = F(t)^2,
  /// a sum of congruences of positive semi-definite matrices. False when the exponential fails (it
  /// cannot with validated Params: |A| <= ~4e3 per second, h <= kMaxSubstepS).
  [[nodiscard]] bool discretize_second_order(Scalar h, Scalar q_v, Covariance& F, Covariance& Q) const noexcept {
    constexpr int kMaxDoublings = 40;
    const Scalar w0 = Scalar(2) * kPi<Scalar> * params_.deck_accel_freq_hz;
    const Scalar zeta = params_.deck_accel_damping;
    const Scalar sd = params_.deck_accel_sd_mps2;
    Covariance A = Covariance::Zero();
    A(kD, kVRel) = Scalar(-1);
    A(kVRel, kADeck) = Scalar(-1);
    A(kADeck, kJDeck) = Scalar(1);
    A(kJDeck, kADeck) = -w0 * w0;
    A(kJDeck, kJDeck) = Scalar(-2) * zeta * w0;
    Covariance Qc = Covariance::Zero();
    Qc(kVRel, kVRel) = q_v;
    Qc(kJDeck, kJDeck) = Scalar(4) * zeta * w0 * w0 * w0 * sd * sd;
    const Scalar q_scale = std::max(Qc(kVRel, kVRel), Qc(kJDeck, kJDeck));  // > 0: q_j > 0 for valid Params
    if (!(q_scale > Scalar(0)) || !std::isfinite(q_scale)) return false;
    Scalar a_norm = A.cwiseAbs().colwise().sum().maxCoeff() * h;  // |A t|, halved with t
    int doublings = 0;
    Scalar t = h;
    while (a_norm > Scalar(0.5)) {
      if (++doublings > kMaxDoublings) return false;
      t *= Scalar(0.5);
      a_norm *= Scalar(0.5);
    }
    Eigen::Matrix<Scalar, 8, 8> M = Eigen::Matrix<Scalar, 8, 8>::Zero();
    M.template topLeftCorner<4, 4>() = -A * t;
    M.template topRightCorner<4, 4>() = (Qc / q_scale) * t;
    M.template bottomRightCorner<4, 4>() = A.transpose() * t;
    Eigen::Matrix<Scalar, 8, 8> E;
    if (!deckland::expm(M, E)) return false;
    F = E.template bottomRightCorner<4, 4>().transpose();
    Q = F * E.template topRightCorner<4, 4>();
    deckland::symmetrize(Q);
    for (int k = 0; k < doublings; ++k) {
      Q = (F * Q * F.transpose() + Q).eval();
      deckland::symmetrize(Q);
      F = (F * F).eval();
    }
    Q *= q_scale;
    return F.allFinite() && Q.allFinite();
  }

  Params params_;
  bool params_ok_ = true;
  State x_ = State::Zero();
  Covariance P_ = Covariance::Zero();
  bool initialized_ = false;
  TimeS t_ = kNaN;                     ///< stamp of x_ (or of the last input while uninitialised)
  TimeS t_accel_ = kNaN;               ///< stamp of the last predict()
  Scalar a_vehicle_ = Scalar(0);       ///< held vehicle acceleration
  bool accel_valid_ = false;
  TimeS t_range_stamp_ = kNaN;         ///< stamp of the last range reading that reached the filter
  TimeS t_vision_stamp_ = kNaN;        ///< same for vision
  TimeS t_last_meas_ = kNaN;           ///< last measurement used
  TimeS t_last_range_ = kNaN;          ///< last range reading used
  TimeS t_last_trusted_range_ = kNaN;  ///< last range reading used from inside the trusted range
  RejectionRun range_run_;
  RejectionRun vision_run_;
  Scalar prev_range_m_ = std::numeric_limits<Scalar>::quiet_NaN();  ///< last usable reading (stamp t_range_stamp_)
  Scalar last_nis_ = Scalar(0);
  HeaveFilterCounters counters_;
  bool suspect_ = false;            ///< the newest fusion is a retractable range reading (range_retract_window_s)
  TimeS t_suspect_ = kNaN;          ///< its stamp
  Scalar suspect_score_ = Scalar(0);  ///< its NIS + ln S against the state without it
  TimeS t_alt_meas_ = kNaN;         ///< t_last_meas_ of the state without it
  TimeS t_alt_trusted_ = kNaN;      ///< t_last_trusted_range_ of the state without it
  State x_alt_ = State::Zero();     ///< the state without it, at time() (valid while suspect_)
  Covariance P_alt_ = Covariance::Zero();
};

}  // namespace deckland
