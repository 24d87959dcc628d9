// tests/fuzz/fuzz_heave_filter.hpp — the estimation harness: HeaveFilter, DeckPredictor, DeckAccelPredictor,
// PadTracker.
//
// Input: a parameter variant for the heave filter and the deck predictor,
// then a sequence of calls with stamps, ranges, tilts, sds, accelerations,
// deck heights and pad measurements decoded from the bytes (the tagged
// numbers and stamps of fuzz_common.hpp: NaN, Inf, huge, denormal, negative,
// repeated, out-of-order and far-jumping values are one byte away).
//
// Byte format (README.md has the table):
//   u8 heave variant  % 4: 0 defaults; 1 the paper's constant-velocity filter
//                     (LandingParams::paper()); 2 NearestEcho + vision fused
//                     with fresh range; 3 decoded: 8 tagged numbers (gate_nis,
//                     reinit_after_rejections, max_gap_s, deck_accel_tau_s,
//                     deck_accel_sd_mps2, range_sd_m, init_v_rel_sd_mps,
//                     accel_timeout_s) — possibly invalid (then InvalidParams);
//                     the reinit byte's top bit selects the second-order deck
//                     acceleration model and 2 more numbers (deck_accel_freq_hz,
//                     deck_accel_damping). Variant 2 is second-order too
//   u8 deck variant   % 4: 0 defaults; 1 fast (0.05 s grid, 0.5 s gap, 2 s
//                     warm-up); 2 slow (1 s grid, 30 s gap); 3 decoded: 3 tagged
//                     numbers (sample_period_s, max_gap_s, forgetting)
//   then records until the end, op = u8 % 12:
//     0 heave.predict(stamp, num accel x0.05)
//     1 heave.update_range(stamp, num range x0.02, num tilt x0.005)
//     2 heave.update_vision(stamp, num distance x0.05, num sd x0.005)
//     3 heave.reset()
//     4 heave.set_params(variant u8 as above)
//     5 deck.push(stamp, num z x0.01), and the same into the DeckAccelPredictor (default params)
//     6 deck.predict(stamp; the clock does not move), and the DeckAccelPredictor's predict
//     7 deck.reset(), and the DeckAccelPredictor's
//     8 pad.update(stamp, num north, east, down x0.1, num yaw x0.03,
//                  u8 cov mode: even = diagonal (3 x num sd x0.01, squared),
//                  odd = full (9 x num x0.001, as given))
//     9 pad queries position_at / velocity_at / acceleration_at / yaw_at (stamp; the clock does not move)
//    10 pad.reset()
//    11 a burst: u8 k, then k+1 repetitions of {predict, update_range} at 30 Hz
//       with a sinusoidal deck (u8 amplitude x0.01 m, u8 period x0.1 s) —
//       reaches long, consistent runs without long inputs
//
// Checks after every call: the status is an enumerator; when initialised,
// HeaveFilter's state and covariance are finite, P is exactly symmetric with
// a non-negative diagonal; DeckPredictor's model, mean and predictions are
// finite; DeckAccelPredictor's maps are finite and its prediction is 0 unless Ok, finite and
// within max_abs_accel_mps2 when Ok; PadTracker's position, velocity, yaw and covariance are finite and
// its covariance symmetric (1e-9 relative).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"

#include "deckland/estimation/deck_accel_predictor.hpp"
#include "deckland/estimation/deck_predictor.hpp"
#include "deckland/estimation/heave_filter.hpp"
#include "deckland/estimation/pad_tracker.hpp"
#include "deckland/vision/pad_in_world.hpp"

namespace deckland::fuzz {

enum class HeaveOp : std::uint8_t {
  Predict = 0,
  UpdateRange,
  UpdateVision,
  Reset,
  SetParams,
  DeckPush,
  DeckPredict,
  DeckReset,
  PadUpdate,
  PadQuery,
  PadReset,
  Burst,
};
inline constexpr int kHeaveOpCount = 12;

[[nodiscard]] inline HeaveFilterParams<double> decode_heave_params(Reader& r, std::uint8_t variant) noexcept {
  HeaveFilterParams<double> p;
  switch (variant % 4) {
    case 0: break;
    case 1:  // the paper's basic filter (as LandingParams::paper())
      p.deck_accel_tau_s = 0.05;
      p.deck_accel_sd_mps2 = 2.0;
      p.range_use_beyond_trusted = false;
      break;
    case 2:
      p.range_tilt_model = RangeTiltModel::NearestEcho;
      p.vision_when_range_fresh = true;
      p.deck_accel_model = DeckAccelModel::SecondOrder;
      break;
    default: {
      p.gate_nis = read_num(r, 0.25);
      const std::uint8_t b = r.u8();
      p.reinit_after_rejections = static_cast<int>((b & 0x7f) % 12) - 1;
      p.max_gap_s = read_num(r, 0.02);
      p.deck_accel_tau_s = read_num(r, 0.02);
      p.deck_accel_sd_mps2 = read_num(r, 0.01);
      p.range_sd_m = read_num(r, 0.0005);
      p.init_v_rel_sd_mps = read_num(r, 0.01);
      p.accel_timeout_s = read_num(r, 0.002);
      if (b & 0x80) {  // the second-order deck acceleration model, with two more numbers
        p.deck_accel_model = DeckAccelModel::SecondOrder;
        p.deck_accel_freq_hz = read_num(r, 0.01);
        p.deck_accel_damping = read_num(r, 0.01);
      }
      break;
    }
  }
  return p;
}

[[nodiscard]] inline DeckPredictorParams<double> decode_deck_params(Reader& r, std::uint8_t variant) noexcept {
  DeckPredictorParams<double> p;
  switch (variant % 4) {
    case 0: break;
    case 1:
      p.sample_period_s = 0.05;
      p.max_gap_s = 0.5;
      p.warmup_s = 2.0;
      break;
    case 2:
      p.sample_period_s = 1.0;
      p.mean_time_constant_s = 60.0;
      p.max_gap_s = 30.0;
      break;
    default:
      p.sample_period_s = read_num(r, 0.002);
      p.max_gap_s = read_num(r, 0.01);
      p.forgetting = 0.9 + read_num(r, 0.0005);
      break;
  }
  return p;
}

inline void check_heave(const HeaveFilter<double>& f, Status s) noexcept {
  FUZZ_CHECK(valid_status(s));
  if (!f.initialized()) return;
  FUZZ_CHECK(f.state().allFinite());
  FUZZ_CHECK(f.covariance().allFinite());
  const HeaveFilter<double>::Covariance& P = f.covariance();
  FUZZ_CHECK(P == P.transpose());  // documented: exactly symmetric
  for (int i = 0; i < 4; ++i) FUZZ_CHECK(P(i, i) >= 0.0);
  FUZZ_CHECK(std::isfinite(f.time()));
  FUZZ_CHECK(std::isfinite(f.sd_d_m()) && std::isfinite(f.sd_v_rel_z_mps()));
}

template <typename Predictor>
void check_deck(const Predictor& d, Status s) noexcept {
  FUZZ_CHECK(valid_status(s));
  FUZZ_CHECK(d.coefficients().allFinite());
  FUZZ_CHECK(std::isfinite(d.mean_m()));
  FUZZ_CHECK(std::isfinite(d.heave_sd_m()));
  FUZZ_CHECK(!std::isinf(d.rmse_1s_m()));
}

inline void check_deck_accel(const DeckAccelPredictor<double>& d, Status s) noexcept {
  FUZZ_CHECK(valid_status(s));
  FUZZ_CHECK(d.weights().allFinite());
}

inline void check_deck_accel_prediction(Status s, double a) noexcept {
  FUZZ_CHECK(valid_status(s));
  if (s == Status::Ok) {
    FUZZ_CHECK(std::isfinite(a) && std::abs(a) <= DeckAccelPredictorParams<double>{}.max_abs_accel_mps2);
  } else {
    FUZZ_CHECK(a == 0.0);
  }
}

inline void check_deck_prediction(Status s, double z, double vz) noexcept {
  FUZZ_CHECK(valid_status(s));
  FUZZ_CHECK(std::isfinite(z) && std::isfinite(vz));
}

inline void check_pad(const PadTracker<double>& p, Status s) noexcept {
  FUZZ_CHECK(valid_status(s));
  if (!p.initialised()) return;
  const double t = p.last_update_s();
  FUZZ_CHECK(std::isfinite(t));
  FUZZ_CHECK(p.position_at(t).allFinite());
  FUZZ_CHECK(p.velocity().allFinite());
  FUZZ_CHECK(p.acceleration().allFinite());
  FUZZ_CHECK(std::isfinite(p.yaw_at(t)) && std::isfinite(p.yaw_rate()));
  FUZZ_CHECK(p.covariance().allFinite());
  FUZZ_CHECK(symmetric(p.covariance(), 1e-9));
}

inline void trace_heave(const HeaveFilter<double>& f) noexcept {
  FUZZ_TRACE("    initialized %d, time %.17g\n", f.initialized() ? 1 : 0, f.time());
  trace_matrix("x", f.state().transpose());
  trace_matrix("P", f.covariance());
  static_cast<void>(f);
}

inline void trace_pad(const PadTracker<double>& p) noexcept {
  FUZZ_TRACE("    initialised %d, t %.17g, yaw %.17g, yaw rate %.17g\n", p.initialised() ? 1 : 0, p.last_update_s(),
             p.yaw_at(p.last_update_s()), p.yaw_rate());
  trace_matrix("position", p.position_at(p.last_update_s()).transpose());
  trace_matrix("velocity", p.velocity().transpose());
  trace_matrix("P", p.covariance());
  static_cast<void>(p);
}

/// Traces decoded heave-filter parameters (FUZZ_TRACE builds only).
inline void trace_heave_params(std::uint8_t variant, const HeaveFilterParams<double>& hp) noexcept {
  FUZZ_TRACE("heave params variant %d: gate_nis %.17g reinit_after_rejections %d max_gap_s %.17g deck_accel_tau_s "
             "%.17g deck_accel_sd_mps2 %.17g range_sd_m %.17g init_v_rel_sd_mps %.17g accel_timeout_s %.17g "
             "model %d freq %.17g damping %.17g -> %s\n",
             variant % 4, hp.gate_nis, hp.reinit_after_rejections, hp.max_gap_s, hp.deck_accel_tau_s,
             hp.deck_accel_sd_mps2, hp.range_sd_m, hp.init_v_rel_sd_mps, hp.accel_timeout_s,
             static_cast<int>(hp.deck_accel_model), hp.deck_accel_freq_hz, hp.deck_accel_damping,
             hp.validate() ? hp.validate() : "valid");
  static_cast<void>(variant);
  static_cast<void>(hp);
}

/// Decodes one input and runs every check. Returns the number of calls made.
inline int run_heave(const std::uint8_t* data, std::size_t size) noexcept {
  Reader r(data, size);
  const std::uint8_t heave_variant = r.u8();
  const HeaveFilterParams<double> hp = decode_heave_params(r, heave_variant);
  const std::uint8_t deck_variant = r.u8();
  const DeckPredictorParams<double> dp = decode_deck_params(r, deck_variant);
  trace_heave_params(heave_variant, hp);
  FUZZ_TRACE("deck params variant %d: sample_period_s %.17g max_gap_s %.17g forgetting %.17g -> %s\n",
             deck_variant % 4, dp.sample_period_s, dp.max_gap_s, dp.forgetting, dp.validate() ? dp.validate() : "valid");
  HeaveFilter<double> heave(hp);
  DeckPredictor<double> deck(dp);
  DeckAccelPredictor<double> deck_accel;
  PadTracker<double> pad;
  double clock = 0.0;
  int calls = 0;
  check_heave(heave, Status::Ok);
  check_deck(deck, Status::Ok);
  while (!r.empty()) {
    ++calls;
    switch (static_cast<HeaveOp>(r.u8() % kHeaveOpCount)) {
      case HeaveOp::Predict: {
        const double t = read_stamp(r, clock);
        const double a = read_num(r, 0.05);
        const Status s = heave.predict(t, a);
        FUZZ_TRACE("heave.predict(%.17g, %.17g) -> %s\n", t, a, to_string(s));
        trace_heave(heave);
        check_heave(heave, s);
        break;
      }
      case HeaveOp::UpdateRange: {
        const double t = read_stamp(r, clock);
        const double range = read_num(r, 0.02);
        const double tilt = read_num(r, 0.005);
        const Status s = heave.update_range(t, range, tilt);
        FUZZ_TRACE("heave.update_range(%.17g, %.17g, %.17g) -> %s\n", t, range, tilt, to_string(s));
        trace_heave(heave);
        check_heave(heave, s);
        break;
      }
      case HeaveOp::UpdateVision: {
        const double t = read_stamp(r, clock);
        const double d = read_num(r, 0.05);
        const double sd = read_num(r, 0.005);
        const Status s = heave.update_vision(t, d, sd);
        FUZZ_TRACE("heave.update_vision(%.17g, %.17g, %.17g) -> %s\n", t, d, sd, to_string(s));
        trace_heave(heave);
        check_heave(heave, s);
        break;
      }
      case HeaveOp::Reset:
        heave.reset();
        FUZZ_TRACE("heave.reset()\n");
        check_heave(heave, Status::Ok);
        break;
      case HeaveOp::SetParams: {
        const std::uint8_t v = r.u8();
        const HeaveFilterParams<double> np = decode_heave_params(r, v);
        trace_heave_params(v, np);
        const Status s = heave.set_params(np);
        FUZZ_TRACE("heave.set_params(variant %d) -> %s\n", v % 4, to_string(s));
        check_heave(heave, s);
        break;
      }
      case HeaveOp::DeckPush: {
        const double t = read_stamp(r, clock);
        const double z = read_num(r, 0.01);
        const Status s = deck.push(t, z);
        FUZZ_TRACE("deck.push(%.17g, %.17g) -> %s  mean %.17g sd %.17g\n", t, z, to_string(s), deck.mean_m(),
                   deck.heave_sd_m());
        check_deck(deck, s);
        const Status sa = deck_accel.push(t, z);
        FUZZ_TRACE("deck_accel.push -> %s\n", to_string(sa));
        check_deck_accel(deck_accel, sa);
        break;
      }
      case HeaveOp::DeckPredict: {
        const double t = read_stamp(r, clock, /*advance=*/false);
        double z = 1.0, vz = 1.0;
        const Status s = deck.predict(t, z, vz);
        FUZZ_TRACE("deck.predict(%.17g) -> %s  z %.17g vz %.17g\n", t, to_string(s), z, vz);
        check_deck_prediction(s, z, vz);
        static_cast<void>(deck.healthy());
        double a = 1.0;
        const Status sa = deck_accel.predict(t, a);
        FUZZ_TRACE("deck_accel.predict(%.17g) -> %s  a %.17g\n", t, to_string(sa), a);
        check_deck_accel_prediction(sa, a);
        break;
      }
      case HeaveOp::DeckReset:
        deck.reset();
        deck_accel.reset();
        FUZZ_TRACE("deck.reset()\n");
        check_deck(deck, Status::Ok);
        check_deck_accel(deck_accel, Status::Ok);
        break;
      case HeaveOp::PadUpdate: {
        PadInWorld<double> m;
        m.t_exposure = read_stamp(r, clock);
        for (int i = 0; i < 3; ++i) m.p_pad_world_m(i) = read_num(r, 0.1);
        m.pad_yaw_rad = read_num(r, 0.03);
        const std::uint8_t mode = r.u8();
        if (mode % 2 == 0) {
          m.cov_e_world.setZero();
          for (int i = 0; i < 3; ++i) {
            const double sd = read_num(r, 0.01);
            m.cov_e_world(i, i) = sd * sd;
          }
        } else {
          for (int i = 0; i < 9; ++i) m.cov_e_world(i / 3, i % 3) = read_num(r, 0.001);
        }
        m.e_world_m = m.p_pad_world_m;
        const Status s = pad.update(m);
        FUZZ_TRACE("pad.update(t_exposure %.17g, yaw %.17g) -> %s\n", m.t_exposure, m.pad_yaw_rad, to_string(s));
        trace_matrix("p_pad_world_m", m.p_pad_world_m.transpose());
        trace_matrix("cov_e_world", m.cov_e_world);
        trace_pad(pad);
        check_pad(pad, s);
        break;
      }
      case HeaveOp::PadQuery: {
        const double t = read_stamp(r, clock, /*advance=*/false);
        FUZZ_TRACE("pad.position_at / yaw_at(%.17g)\n", t);
        if (pad.initialised()) {
          FUZZ_CHECK(pad.position_at(t).allFinite());
          FUZZ_CHECK(pad.velocity_at(t).allFinite());
          FUZZ_CHECK(pad.acceleration_at(t).allFinite());
          FUZZ_CHECK(std::isfinite(pad.yaw_at(t)));
        }
        break;
      }
      case HeaveOp::PadReset:
        pad.reset();
        FUZZ_TRACE("pad.reset()\n");
        check_pad(pad, Status::Ok);
        break;
      case HeaveOp::Burst: {
        const int k = r.u8() + 1;
        const double amp = 0.01 * r.u8();
        const double period = 0.1 * (r.u8() + 1);
        FUZZ_TRACE("burst: %d x {predict, update_range} at 30 Hz, amplitude %.17g m, period %.17g s\n", k, amp,
                   period);
        for (int i = 0; i < k; ++i) {
          clock += 1.0 / 30.0;
          const double d = 1.0 + amp * std::sin(2.0 * kPi<double> * clock / period);
          const Status sp = heave.predict(clock, 0.0);
          FUZZ_TRACE("  heave.predict(%.17g, 0) -> %s\n", clock, to_string(sp));
          check_heave(heave, sp);
          const Status sr = heave.update_range(clock, d, 0.0);
          FUZZ_TRACE("  heave.update_range(%.17g, %.17g, 0) -> %s\n", clock, d, to_string(sr));
          check_heave(heave, sr);
        }
        break;
      }
    }
  }
  return calls;
}

// ------------------------------------------------------------------ encoder (seed generator)

/// Builds heave inputs in the format above (tagged numbers, stamps in 2 ms ticks).
class HeaveInputWriter {
 public:
  HeaveInputWriter(std::uint8_t heave_variant, std::uint8_t deck_variant) {
    w_.u8(heave_variant);
    w_.u8(deck_variant);
  }
  void predict(int ticks, double a) {
    op(HeaveOp::Predict);
    write_stamp_ticks(w_, ticks, clock_);
    write_num(w_, a, 0.05);
  }
  void range(int ticks, double r, double tilt) {
    op(HeaveOp::UpdateRange);
    write_stamp_ticks(w_, ticks, clock_);
    write_num(w_, r, 0.02);
    write_num(w_, tilt, 0.005);
  }
  void vision(int ticks, double d, double sd) {
    op(HeaveOp::UpdateVision);
    write_stamp_ticks(w_, ticks, clock_);
    write_num(w_, d, 0.05);
    write_num(w_, sd, 0.005);
  }
  void deck_push(int ticks, double z) {
    op(HeaveOp::DeckPush);
    write_stamp_ticks(w_, ticks, clock_);
    write_num(w_, z, 0.01);
  }
  void deck_predict(int ticks) {
    op(HeaveOp::DeckPredict);
    write_stamp_ticks(w_, ticks, clock_, /*advance=*/false);
  }
  void pad_update(int ticks, const Vec3<double>& p, double yaw, double sd) {
    op(HeaveOp::PadUpdate);
    write_stamp_ticks(w_, ticks, clock_);
    for (int i = 0; i < 3; ++i) write_num(w_, p(i), 0.1);
    write_num(w_, yaw, 0.03);
    w_.u8(0);
    for (int i = 0; i < 3; ++i) write_num(w_, sd, 0.01);
  }
  void pad_query(int ticks) {
    op(HeaveOp::PadQuery);
    write_stamp_ticks(w_, ticks, clock_, /*advance=*/false);
  }
  /// A range reading `dt` s (-32..+32) from the clock (a jump; moves the clock).
  void range_jump(double dt, double r) {
    op(HeaveOp::UpdateRange);
    write_stamp_jump(w_, dt, clock_);
    write_num(w_, r, 0.02);
    write_num(w_, 0.0, 0.005);
  }
  /// A special stamp (special_value index) in a range record.
  void range_special_stamp(std::size_t special, double r) {
    op(HeaveOp::UpdateRange);
    w_.u8(static_cast<std::uint8_t>(0xE0 + special % kSpecialCount));
    if (std::isfinite(special_value(special))) clock_ = special_value(special);
    write_num(w_, r, 0.02);
    write_num(w_, 0.0, 0.005);
  }
  void range_special_value(int ticks, std::size_t special) {
    op(HeaveOp::UpdateRange);
    write_stamp_ticks(w_, ticks, clock_);
    write_special(w_, special);
    write_num(w_, 0.0, 0.005);
  }
  void reset() { op(HeaveOp::Reset); }
  void burst(int k, int amp_cm, int period_ds) {
    op(HeaveOp::Burst);
    w_.u8(static_cast<std::uint8_t>(k));
    w_.u8(static_cast<std::uint8_t>(amp_cm));
    w_.u8(static_cast<std::uint8_t>(period_ds));
    clock_ += (k + 1) / 30.0;  // approximately; later stamps are relative anyway
  }
  [[nodiscard]] double clock() const noexcept { return clock_; }
  [[nodiscard]] const std::vector<std::uint8_t>& bytes() const noexcept { return w_.bytes(); }

 private:
  void op(HeaveOp o) { w_.u8(static_cast<std::uint8_t>(o)); }
  Writer w_;
  double clock_ = 0.0;
};

}  // namespace deckland::fuzz
