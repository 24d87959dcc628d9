// Tests of estimation/heave_filter.hpp: the acceptance scenario of issue 3 (synthetic heave, spikes,
// dropouts) and unit tests of every input path. Noise comes from deckland::sim::Rng only.
#include "deckland/estimation/heave_filter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "alloc_counter.hpp"
#include "test_helpers.hpp"
#include "deckland/sim/random.hpp"

namespace deckland {
namespace {

constexpr double kPiD = 3.14159265358979323846;

/// Deck heave (NED z of the deck minus its mean, m) as a sum of sinusoids.
struct Heave {
  static constexpr int kN = 6;
  double amp[kN]{};
  double omega[kN]{};
  double phase[kN]{};

  /// Significant height hs_m = 4 sd of the record over [t0_s, t1_s] (the amplitudes are scaled so the
  /// realised record has exactly that height: a handful of close frequencies beats, and a 60 s window
  /// of unscaled components can have half or twice the nominal height); periods uniform in
  /// [t_min_s, t_max_s]; random phases.
  static Heave make(sim::Rng& rng, double hs_m, double t_min_s, double t_max_s, double t0_s = 5.0,
                    double t1_s = 65.0) {
    Heave h;
    for (int i = 0; i < kN; ++i) {
      h.amp[i] = 1.0;
      h.omega[i] = 2.0 * kPiD / rng.uniform(t_min_s, t_max_s);
      h.phase[i] = rng.uniform(0.0, 2.0 * kPiD);
    }
    double s2 = 0.0;
    int n = 0;
    for (double t = t0_s; t <= t1_s; t += 1.0 / 30.0, ++n) s2 += h.z(t) * h.z(t);
    const double scale = (hs_m / 4.0) / std::sqrt(s2 / n);
    for (double& a : h.amp) a *= scale;
    return h;
  }
  [[nodiscard]] double z(double t) const {
    double s = 0.0;
    for (int i = 0; i < kN; ++i) s += amp[i] * std::sin(omega[i] * t + phase[i]);
    return s;
  }
  [[nodiscard]] double v(double t) const {
    double s = 0.0;
    for (int i = 0; i < kN; ++i) s += amp[i] * omega[i] * std::cos(omega[i] * t + phase[i]);
    return s;
  }
};

double nan_d() { return std::numeric_limits<double>::quiet_NaN(); }
double inf_d() { return std::numeric_limits<double>::infinity(); }

/// The paper's "basic Kalman filter" as a reference: constant velocity on [d, v_rel], white relative
/// acceleration of PSD q (0.01 m^2/s^3 was the best of 0.005-0.05 on this signal), same 4-sd gate.
struct ConstantVelocityReference {
  double q = 0.01, r = 1e-4, gate = 16.0;
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  Eigen::Matrix2d P = Eigen::Matrix2d::Zero();
  double t = 0.0;
  bool init = false;
  void update(double t_new, double z) {
    if (!init) {
      x << z, 0.0;
      P << r, 0.0, 0.0, 0.25;
      t = t_new;
      init = true;
      return;
    }
    const double h = t_new - t;
    t = t_new;
    Eigen::Matrix2d F;
    F << 1.0, -h, 0.0, 1.0;
    Eigen::Matrix2d Q;
    Q << h * h * h / 3.0, -h * h / 2.0, -h * h / 2.0, h;
    x = F * x;
    P = F * P * F.transpose() + q * Q;
    const double S = P(0, 0) + r, y = z - x(0);
    if (y * y / S > gate) return;
    const Eigen::Vector2d K = P.col(0) / S;
    x += K * y;
    Eigen::Matrix2d A = Eigen::Matrix2d::Identity();
    A.col(0) -= K;
    P = A * P * A.transpose() + r * K * K.transpose();
  }
};

struct AcceptanceResult {
  double rmse_v_rel_mps = 0.0;
  double rmse_d_m = 0.0;
  double rmse_v_rel_cv_mps = 0.0;  ///< the constant-velocity reference on the same readings
  double sd_v_deck_mps = 0.0;
  int spikes = 0;
  int spikes_accepted = 0;
  int good_rejected = 0;
  int samples = 0;
  int reinits = 0;
};

/// GIVEN a deck heaving with 0.3 m significant height and 4-6 s periods under a vehicle hovering
/// 0.5 m above the mean deck, a 30 Hz range sensor with 1 cm noise, 2 % spikes of +-0.5 m and 5 %
/// dropouts, and (optionally) the autopilot's vertical acceleration at 120 Hz with 0.05 m/s^2 noise;
/// WHEN the filter runs for 65 s; THEN we score v_rel and d after 5 s.
template <typename Scalar>
AcceptanceResult run_acceptance(std::uint64_t seed, bool with_accel) {
  sim::Rng rng(seed);
  sim::Rng wave_rng = rng.split(1);
  sim::Rng meas_rng = rng.split(2);
  sim::Rng accel_rng = rng.split(3);
  const Heave heave = Heave::make(wave_rng, 0.3, 4.0, 6.0);
  HeaveFilter<Scalar> f;
  ConstantVelocityReference cv;
  AcceptanceResult r;
  double se_v = 0.0, se_d = 0.0, se_cv = 0.0, sum_v2 = 0.0;
  const int ticks = 65 * 120;
  for (int k = 0; k <= ticks; ++k) {
    const double t = k / 120.0;
    if (with_accel) {
      const double a = 0.05 * accel_rng.normal();  // hovering: true acceleration 0
      const Status s = f.predict(t, static_cast<Scalar>(a));
      EXPECT_TRUE(s == Status::Ok || s == Status::NotInitialized) << to_string(s);
    }
    if (k % 4 != 0) continue;  // 30 Hz range
    const double d_true = 0.5 + heave.z(t);
    const double v_rel_true = -heave.v(t);  // vehicle still: v_rel = -v_deck
    const bool dropout = meas_rng.bernoulli(0.05);
    const bool spike = meas_rng.bernoulli(0.02);
    const double spike_sign = meas_rng.bernoulli(0.5) ? 1.0 : -1.0;
    const double noise = 0.01 * meas_rng.normal();
    if (!dropout) {
      const double z = d_true + noise + (spike ? 0.5 * spike_sign : 0.0);
      const Status s = f.update_range(t, static_cast<Scalar>(z), Scalar(0));
      cv.update(t, z);
      if (spike) {
        ++r.spikes;
        if (accepted(s) || s == Status::TimeGap) ++r.spikes_accepted;
      } else if (!accepted(s)) {
        ++r.good_rejected;
      }
    }
    if (t >= 5.0) {
      EXPECT_TRUE(f.initialized());
      const double ev = static_cast<double>(f.v_rel_z_mps()) - v_rel_true;
      const double ed = static_cast<double>(f.d_m()) - d_true;
      se_v += ev * ev;
      se_d += ed * ed;
      se_cv += (cv.x(1) - v_rel_true) * (cv.x(1) - v_rel_true);
      sum_v2 += v_rel_true * v_rel_true;
      ++r.samples;
    }
  }
  r.rmse_v_rel_mps = std::sqrt(se_v / r.samples);
  r.rmse_d_m = std::sqrt(se_d / r.samples);
  r.rmse_v_rel_cv_mps = std::sqrt(se_cv / r.samples);
  r.sd_v_deck_mps = std::sqrt(sum_v2 / r.samples);
  r.reinits = static_cast<int>(f.counters().reinitializations);
  return r;
}

template <typename T>
class HeaveFilterTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(HeaveFilterTyped, Scalars);

TYPED_TEST(HeaveFilterTyped, AcceptanceSyntheticHeaveWithSpikesAndDropouts) {
  using Scalar = TypeParam;
  std::printf("  heave filter acceptance (%s): Hs 0.3 m, T 4-6 s, 30 Hz, 1 cm noise, 2%% spikes, 5%% dropouts\n",
              sizeof(Scalar) == 4 ? "float" : "double");
  std::printf("  %-6s %-6s %10s %10s %10s %10s %7s %8s %6s %7s\n", "seed", "accel", "rmse_v", "rmse_d", "cv_rmse_v",
              "sd_v_deck", "spikes", "accepted", "good_x", "reinit");
  double worst = 0.0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    for (const bool with_accel : {true, false}) {
      const AcceptanceResult r = run_acceptance<Scalar>(seed, with_accel);
      std::printf("  %-6llu %-6s %10.4f %10.4f %10.4f %10.4f %7d %8d %6d %7d\n", static_cast<unsigned long long>(seed),
                  with_accel ? "yes" : "no", r.rmse_v_rel_mps, r.rmse_d_m, r.rmse_v_rel_cv_mps, r.sd_v_deck_mps,
                  r.spikes, r.spikes_accepted, r.good_rejected, r.reinits);
      // THEN the relative velocity is within 0.04 m/s RMS over 60 s after convergence,
      EXPECT_LE(r.rmse_v_rel_mps, 0.04) << "seed " << seed << " accel " << with_accel;
      // (and better than the paper's constant-velocity filter on the same readings),
      EXPECT_LT(r.rmse_v_rel_mps, r.rmse_v_rel_cv_mps);
      EXPECT_GE(r.samples, 60 * 30);
      // no spike was ever accepted,
      EXPECT_GT(r.spikes, 10);
      EXPECT_EQ(r.spikes_accepted, 0);
      // the distance is at the noise level and the filter never restarted.
      EXPECT_LE(r.rmse_d_m, 0.01);
      EXPECT_EQ(r.reinits, 0);
      worst = std::max(worst, r.rmse_v_rel_mps);
    }
  }
  std::printf("  worst relative-velocity RMSE: %.4f m/s (limit 0.04)\n", worst);
}

TYPED_TEST(HeaveFilterTyped, ConvergesOnExactData) {
  using Scalar = TypeParam;
  // GIVEN exact readings of a deck heaving as a 5 s sinusoid of 0.1 m amplitude under a still vehicle,
  // and a filter told the readings are precise (1 mm)
  HeaveFilterParams<Scalar> p;
  p.range_sd_m = Scalar(0.001);
  HeaveFilter<Scalar> f(p);
  const double w = 2.0 * kPiD / 5.0;
  double max_ev = 0.0, max_ed = 0.0;
  for (int k = 0; k <= 30 * 30; ++k) {
    const double t = k / 30.0;
    const double d = 0.5 + 0.1 * std::sin(w * t);
    ASSERT_TRUE(accepted(f.update_range(t, static_cast<Scalar>(d), Scalar(0))));
    // THEN after 10 s the estimates follow the truth closely
    if (t > 10.0) {
      max_ev = std::max(max_ev, std::abs(static_cast<double>(f.v_rel_z_mps()) + 0.1 * w * std::cos(w * t)));
      max_ed = std::max(max_ed, std::abs(static_cast<double>(f.d_m()) - d));
    }
  }
  EXPECT_LT(max_ev, 0.01);
  EXPECT_LT(max_ed, 0.002);
  EXPECT_TRUE(f.healthy(30.0));
}

TYPED_TEST(HeaveFilterTyped, BadInputsAnswerAStatusAndChangeNothing) {
  using Scalar = TypeParam;
  HeaveFilter<Scalar> f;
  for (int k = 0; k <= 60; ++k) ASSERT_TRUE(accepted(f.update_range(k / 30.0, Scalar(0.5), Scalar(0))));
  ASSERT_EQ(f.predict(2.0, Scalar(0)), Status::Ok);
  const auto x0 = f.state();
  const auto P0 = f.covariance();
  const TimeS t0 = f.time();
  const auto c0 = f.counters();
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  struct Case {
    const char* what;
    Status got;
    Status want;
  };
  const Case cases[] = {
      {"range: NaN stamp", f.update_range(nan_d(), Scalar(0.5), Scalar(0)), Status::TimeNonFinite},
      {"range: Inf stamp", f.update_range(inf_d(), Scalar(0.5), Scalar(0)), Status::TimeNonFinite},
      {"range: out of order", f.update_range(1.5, Scalar(0.5), Scalar(0)), Status::TimeOutOfOrder},
      {"range: repeated", f.update_range(2.0, Scalar(0.5), Scalar(0)), Status::TimeRepeated},
      {"range: NaN", f.update_range(2.1, nan, Scalar(0)), Status::NonFinite},
      {"range: Inf", f.update_range(2.1, inf, Scalar(0)), Status::NonFinite},
      {"range: NaN tilt", f.update_range(2.1, Scalar(0.5), nan), Status::NonFinite},
      {"range: negative", f.update_range(2.1, Scalar(-0.5), Scalar(0)), Status::InvalidArgument},
      {"range: dead zone", f.update_range(2.1, Scalar(0.1), Scalar(0)), Status::InDeadZone},
      {"range: at dead-zone floor", f.update_range(2.1, Scalar(0.2), Scalar(0)), Status::InDeadZone},
      {"range: beyond max", f.update_range(2.1, Scalar(4.5), Scalar(0)), Status::OutOfRange},
      {"range: tilt", f.update_range(2.1, Scalar(0.5), Scalar(0.6)), Status::TiltTooLarge},
      {"range: negative tilt", f.update_range(2.1, Scalar(0.5), Scalar(-0.6)), Status::TiltTooLarge},
      {"predict: NaN stamp", f.predict(nan_d(), Scalar(0)), Status::TimeNonFinite},
      {"predict: out of order", f.predict(1.9, Scalar(0)), Status::TimeOutOfOrder},
      {"predict: repeated", f.predict(2.0, Scalar(0)), Status::TimeRepeated},
      {"predict: Inf accel", f.predict(2.1, inf), Status::NonFinite},
      {"vision: NaN", f.update_vision(2.1, nan, Scalar(0.05)), Status::NonFinite},
      {"vision: NaN sd", f.update_vision(2.1, Scalar(0.5), nan), Status::NonFinite},
      {"vision: zero sd", f.update_vision(2.1, Scalar(0.5), Scalar(0)), Status::InvalidArgument},
      {"vision: negative distance", f.update_vision(2.1, Scalar(-0.5), Scalar(0.05)), Status::InvalidArgument},
      {"vision: huge sd", f.update_vision(2.1, Scalar(0.5), Scalar(1e30)), Status::InvalidArgument},
      {"vision: beyond max distance", f.update_vision(2.1, Scalar(1e30), Scalar(0.05)), Status::OutOfRange},
      {"vision: out of order", f.update_vision(1.0, Scalar(0.5), Scalar(0.05)), Status::TimeOutOfOrder},
      {"vision: superseded by fresh range", f.update_vision(2.05, Scalar(0.5), Scalar(0.05)), Status::OutOfRange},
  };
  for (const Case& c : cases) EXPECT_EQ(c.got, c.want) << c.what << ": " << to_string(c.got);
  EXPECT_EQ(f.state(), x0);
  EXPECT_EQ(f.covariance(), P0);
  EXPECT_EQ(f.time(), t0);
  EXPECT_TRUE(f.state().allFinite());
  EXPECT_EQ(f.counters().range_accepted, c0.range_accepted);
  EXPECT_EQ(f.counters().range_unusable, c0.range_unusable + 5);
  EXPECT_EQ(f.counters().vision_superseded, c0.vision_superseded + 1);
  // A NaN acceleration is "not available", not an error.
  EXPECT_EQ(f.predict(2.1, nan), Status::Ok);
  EXPECT_TRUE(f.state().allFinite());
}

TEST(HeaveFilter, InvalidParamsAreNamedAndRefused) {
  HeaveFilterParams<double> p;
  EXPECT_EQ(p.validate(), nullptr);
  struct Bad {
    void (*mutate)(HeaveFilterParams<double>&);
    const char* name;
  };
  const Bad bad[] = {
      {[](HeaveFilterParams<double>& q) { q.range_sd_m = 0.0; }, "range_sd_m"},
      {[](HeaveFilterParams<double>& q) { q.range_sd_growth_beyond_trusted = -1.0; }, "range_sd_growth_beyond_trusted"},
      {[](HeaveFilterParams<double>& q) { q.range_dead_zone_m = nan_d(); }, "range_dead_zone_m"},
      {[](HeaveFilterParams<double>& q) { q.range_trusted_max_m = 0.1; }, "range_trusted_max_m"},
      {[](HeaveFilterParams<double>& q) { q.range_max_m = 0.5; }, "range_max_m"},
      {[](HeaveFilterParams<double>& q) { q.range_max_tilt_rad = 2.0; }, "range_max_tilt_rad"},
      {[](HeaveFilterParams<double>& q) { q.range_tilt_model = static_cast<RangeTiltModel>(7); }, "range_tilt_model"},
      {[](HeaveFilterParams<double>& q) { q.deck_accel_model = static_cast<DeckAccelModel>(9); }, "deck_accel_model"},
      {[](HeaveFilterParams<double>& q) { q.deck_accel_freq_hz = 0.0; }, "deck_accel_freq_hz"},
      {[](HeaveFilterParams<double>& q) { q.deck_accel_freq_hz = 11.0; }, "deck_accel_freq_hz"},
      {[](HeaveFilterParams<double>& q) { q.deck_accel_damping = 0.01; }, "deck_accel_damping"},
      {[](HeaveFilterParams<double>& q) { q.deck_accel_damping = nan_d(); }, "deck_accel_damping"},
      {[](HeaveFilterParams<double>& q) { q.gate_nis = -1.0; }, "gate_nis"},
      {[](HeaveFilterParams<double>& q) { q.reinit_after_rejections = 0; }, "reinit_after_rejections"},
      {[](HeaveFilterParams<double>& q) { q.reinit_consistency_m = 0.0; }, "reinit_consistency_m"},
      {[](HeaveFilterParams<double>& q) { q.reinit_consistency_rate_mps = nan_d(); }, "reinit_consistency_rate_mps"},
      {[](HeaveFilterParams<double>& q) { q.reinit_consistency_sd = -1.0; }, "reinit_consistency_sd"},
      {[](HeaveFilterParams<double>& q) { q.reinit_cross_source_s = 61.0; }, "reinit_cross_source_s"},
      {[](HeaveFilterParams<double>& q) { q.range_jump_sd = nan_d(); }, "range_jump_sd"},
      {[](HeaveFilterParams<double>& q) { q.range_confirm_nis = -1.0; }, "range_confirm_nis"},
      {[](HeaveFilterParams<double>& q) { q.range_confirm_sd = nan_d(); }, "range_confirm_sd"},
      {[](HeaveFilterParams<double>& q) { q.range_confirm_window_s = -0.1; }, "range_confirm_window_s"},
      {[](HeaveFilterParams<double>& q) { q.range_retract_window_s = nan_d(); }, "range_retract_window_s"},
      {[](HeaveFilterParams<double>& q) { q.max_gap_s = inf_d(); }, "max_gap_s"},
      {[](HeaveFilterParams<double>& q) { q.accel_timeout_s = -1.0; }, "accel_timeout_s"},
      {[](HeaveFilterParams<double>& q) { q.accel_noise_psd = nan_d(); }, "accel_noise_psd"},
      {[](HeaveFilterParams<double>& q) { q.accel_unknown_psd = -1.0; }, "accel_unknown_psd"},
      {[](HeaveFilterParams<double>& q) { q.deck_accel_sd_mps2 = 0.0; }, "deck_accel_sd_mps2"},
      {[](HeaveFilterParams<double>& q) { q.deck_accel_tau_s = 0.0; }, "deck_accel_tau_s"},
      {[](HeaveFilterParams<double>& q) { q.init_v_rel_sd_mps = 0.0; }, "init_v_rel_sd_mps"},
      {[](HeaveFilterParams<double>& q) { q.healthy_range_age_s = 0.0; }, "healthy_range_age_s"},
      {[](HeaveFilterParams<double>& q) { q.healthy_max_sd_d_m = 0.0; }, "healthy_max_sd_d_m"},
      {[](HeaveFilterParams<double>& q) { q.healthy_max_sd_v_mps = 0.0; }, "healthy_max_sd_v_mps"},
      {[](HeaveFilterParams<double>& q) { q.vision_max_distance_m = 0.0; }, "vision_max_distance_m"},
      {[](HeaveFilterParams<double>& q) { q.vision_max_sd_m = -1.0; }, "vision_max_sd_m"},
      // upper (and lower) bounds that keep every variance finite: the fuzzer found an initial
      // covariance of (3e267)^2 = Inf from deck_accel_sd_mps2 = 3e267
      {[](HeaveFilterParams<double>& q) { q.deck_accel_sd_mps2 = 3e267; }, "deck_accel_sd_mps2"},
      {[](HeaveFilterParams<double>& q) { q.init_v_rel_sd_mps = 1e200; }, "init_v_rel_sd_mps"},
      {[](HeaveFilterParams<double>& q) { q.range_sd_m = 1e-300; }, "range_sd_m"},
      {[](HeaveFilterParams<double>& q) { q.range_sd_m = 1e3; }, "range_sd_m"},
      {[](HeaveFilterParams<double>& q) { q.range_sd_growth_beyond_trusted = 1e3; }, "range_sd_growth_beyond_trusted"},
      {[](HeaveFilterParams<double>& q) { q.range_max_m = 1e6; }, "range_max_m"},
      {[](HeaveFilterParams<double>& q) { q.deck_accel_tau_s = 1e-9; }, "deck_accel_tau_s"},
      {[](HeaveFilterParams<double>& q) { q.deck_accel_tau_s = 1e9; }, "deck_accel_tau_s"},
      {[](HeaveFilterParams<double>& q) { q.accel_noise_psd = 1e9; }, "accel_noise_psd"},
      {[](HeaveFilterParams<double>& q) { q.accel_unknown_psd = 1e9; }, "accel_unknown_psd"},
      {[](HeaveFilterParams<double>& q) { q.max_vehicle_accel_mps2 = 1e9; }, "max_vehicle_accel_mps2"},
      {[](HeaveFilterParams<double>& q) { q.vision_max_distance_m = 1e9; }, "vision_max_distance_m"},
      {[](HeaveFilterParams<double>& q) { q.vision_max_sd_m = 1e9; }, "vision_max_sd_m"},
  };
  for (const Bad& b : bad) {
    HeaveFilterParams<double> q;
    b.mutate(q);
    ASSERT_NE(q.validate(), nullptr) << b.name;
    EXPECT_STREQ(q.validate(), b.name);
    HeaveFilter<double> f(q);
    EXPECT_FALSE(f.params_ok());
    EXPECT_EQ(f.update_range(1.0, 0.5, 0.0), Status::InvalidParams);
    EXPECT_EQ(f.predict(1.0, 0.0), Status::InvalidParams);
    EXPECT_EQ(f.update_vision(1.0, 0.5, 0.1), Status::InvalidParams);
    HeaveFilter<double> g;
    EXPECT_EQ(g.set_params(q), Status::InvalidParams);
    EXPECT_TRUE(g.params_ok());
  }
}

TYPED_TEST(HeaveFilterTyped, ReinitialisesAfterNConsistentRejectionsWhenTheVehicleReallyJumped) {
  using Scalar = TypeParam;
  HeaveFilter<Scalar> f;
  int k = 0;
  for (; k <= 90; ++k) ASSERT_EQ(f.update_range(k / 30.0, Scalar(0.5), Scalar(0)), Status::Ok);
  // GIVEN a converged filter WHEN the distance steps by +0.3 m (the vehicle passed over a step)
  // the first reading at the new distance is a jump from the previous one (range_jump_m): rejected
  // before the gate, it does not count toward the re-initialisation
  EXPECT_EQ(f.update_range(k++ / 30.0, Scalar(0.8), Scalar(0)), Status::GateRejected);
  EXPECT_EQ(f.consecutive_rejections(), 0);
  EXPECT_EQ(f.counters().range_jumps, 1u);
  const int n = f.params().reinit_after_rejections;
  for (int i = 1; i < n; ++i, ++k) {
    EXPECT_EQ(f.update_range(k / 30.0, Scalar(0.8), Scalar(0)), Status::GateRejected) << i;
    EXPECT_EQ(f.consecutive_rejections(), i);
  }
  // THEN the Nth consistent rejection restarts the filter on the new distance
  EXPECT_EQ(f.update_range(k / 30.0, Scalar(0.8), Scalar(0)), Status::Reinitialized);
  ++k;
  EXPECT_EQ(f.consecutive_rejections(), 0);
  EXPECT_NEAR(static_cast<double>(f.d_m()), 0.8, 1e-6);
  EXPECT_EQ(f.counters().reinitializations, 1u);
  // and the following readings are accepted.
  for (int i = 0; i < 30; ++i, ++k) EXPECT_EQ(f.update_range(k / 30.0, Scalar(0.8), Scalar(0)), Status::Ok);
  EXPECT_NEAR(static_cast<double>(f.d_m()), 0.8, 1e-3);
  EXPECT_NEAR(static_cast<double>(f.v_rel_z_mps()), 0.0, 0.02);
}

TEST(HeaveFilter, TheReinitialisationRunAllowsForTheNoiseOfFarReadings) {
  // GIVEN a filter converged on a deck 1.0 m below
  const auto converged = [] {
    HeaveFilter<double> f;
    for (int k = 0; k <= 90; ++k) EXPECT_EQ(f.update_range(k / 30.0, 1.0, 0.0), Status::Ok);
    return f;
  };
  // WHEN the readings move to 2.0 m with +-6 cm of noise (the sensor's sd there is ~5 cm): consecutive
  // ones differ by 0.12 m, more than reinit_consistency_m, less than a jump (range_jump_m + 1 m/s x dt)
  const auto feed = [](HeaveFilter<double>& f, int readings) {
    int reinit = 0;
    for (int i = 0; i < readings; ++i) {
      const Status s = f.update_range((91 + i) / 30.0, 2.0 + (i % 2 ? -0.06 : 0.06), 0.0);
      EXPECT_TRUE(s == Status::GateRejected || s == Status::Reinitialized || s == Status::Ok) << to_string(s);
      if (s == Status::Reinitialized) ++reinit;
    }
    return reinit;
  };
  HeaveFilter<double> f = converged();
  const int n = f.params().reinit_after_rejections;
  // THEN the run of N consistent rejections after the first (a jump) restarts the filter on them
  EXPECT_EQ(feed(f, n + 1), 1);
  EXPECT_NEAR(f.d_m(), 2.0, 0.1);
  // while with the tolerance fixed at reinit_consistency_m (the rule before 2026-12-21) every pair
  // restarts the run: the filter stays locked on a deck that is not there until max_gap_s (1 s) ends it
  HeaveFilter<double> fixed = converged();
  HeaveFilterParams<double> q = fixed.params();
  q.reinit_consistency_rate_mps = 0.0;
  q.reinit_consistency_sd = 0.0;
  ASSERT_EQ(fixed.set_params(q), Status::Ok);
  EXPECT_EQ(feed(fixed, 29), 0);
  EXPECT_EQ(fixed.counters().reinitializations, 0u);
  EXPECT_NEAR(fixed.d_m(), 1.0, 0.01);
}

TEST(HeaveFilter, TwoSourcesAgreeingAgainstTheEstimateRestartItAtOnce) {
  // GIVEN a filter that saw the distance open at 1 m/s (1.0 -> 1.5 m in 0.5 s) and then nothing for
  // 0.8 s: it dead-reckons on, ~0.8 m past where the deck stopped
  const auto diverged = [](double cross_s) {
    HeaveFilterParams<double> q;
    q.reinit_cross_source_s = cross_s;
    HeaveFilter<double> f(q);
    int k = 0;
    for (; k <= 90; ++k) EXPECT_EQ(f.update_range(k / 30.0, 1.0, 0.0), Status::Ok);
    for (int i = 1; i <= 15; ++i, ++k) EXPECT_EQ(f.update_range(k / 30.0, 1.0 + i / 30.0, 0.0), Status::Ok);
    return f;
  };
  const double t_vision = 106 / 30.0 + 0.8;
  HeaveFilter<double> f = diverged(0.3);
  ASSERT_EQ(f.predict(t_vision, 0.0), Status::Ok);
  ASSERT_GT(f.d_m(), 2.0) << "precondition: the estimate ran on";
  // WHEN vision measures 1.5 m (rejected by the gate) and a range reading 33 ms later agrees
  EXPECT_EQ(f.update_vision(t_vision, 1.5, 0.03), Status::GateRejected);
  EXPECT_EQ(f.consecutive_vision_rejections(), 1);
  // THEN the filter restarts on the range reading at once, with no velocity (the one it had was wrong)
  EXPECT_EQ(f.update_range(t_vision + 1 / 30.0, 1.5, 0.0), Status::Reinitialized);
  EXPECT_NEAR(f.d_m(), 1.5, 1e-9);
  EXPECT_EQ(f.v_rel_z_mps(), 0.0);
  EXPECT_EQ(f.consecutive_vision_rejections(), 0);
  EXPECT_EQ(f.consecutive_rejections(), 0);
  EXPECT_EQ(f.counters().reinitializations, 1u);
  EXPECT_EQ(f.update_range(t_vision + 2 / 30.0, 1.5, 0.0), Status::Ok);
  // and with the cross-source restart off the range reading is only rejected
  HeaveFilter<double> off = diverged(0.0);
  ASSERT_EQ(off.update_vision(t_vision, 1.5, 0.03), Status::GateRejected);
  EXPECT_EQ(off.update_range(t_vision + 1 / 30.0, 1.5, 0.0), Status::GateRejected);
  EXPECT_EQ(off.counters().reinitializations, 0u);
  // nor does a vision rejection that disagrees with the range reading (far off, on the other side)
  HeaveFilter<double> split = diverged(0.3);
  ASSERT_EQ(split.update_vision(t_vision, 3.6, 0.03), Status::GateRejected);
  EXPECT_EQ(split.update_range(t_vision + 1 / 30.0, 1.5, 0.0), Status::GateRejected);
  EXPECT_EQ(split.counters().reinitializations, 0u);
}

TEST(HeaveFilter, RecoversWhenItStartedOnASpike) {
  // GIVEN a first reading that is a spike (3.0 m over a deck 0.5 m below)
  HeaveFilter<double> f;
  ASSERT_EQ(f.update_range(0.0, 3.0, 0.0), Status::Ok);
  // WHEN the true readings follow THEN they are rejected until N of them agree, and the filter restarts on them
  // (the first is also a jump from the spike, range_jump_m, and is not counted: N + 1 readings in all)
  int k = 1;
  for (; k <= f.params().reinit_after_rejections; ++k) EXPECT_EQ(f.update_range(k / 30.0, 0.5, 0.0), Status::GateRejected);
  EXPECT_EQ(f.update_range(k++ / 30.0, 0.5, 0.0), Status::Reinitialized);
  for (int i = 0; i < 30; ++i, ++k) EXPECT_EQ(f.update_range(k / 30.0, 0.5, 0.0), Status::Ok);
  EXPECT_NEAR(f.d_m(), 0.5, 1e-3);
  EXPECT_NEAR(f.v_rel_z_mps(), 0.0, 0.05);
}

TEST(HeaveFilter, InconsistentSpikesNeverChainIntoAReinitialisation) {
  HeaveFilter<double> f;
  int k = 0;
  for (; k <= 90; ++k) ASSERT_EQ(f.update_range(k / 30.0, 0.5, 0.0), Status::Ok);
  // GIVEN a burst of wild readings that disagree with each other
  const double wild[] = {1.1, 3.0, 0.25, 2.2, 1.5, 3.6, 0.9, 2.9, 1.3, 3.3};
  for (double z : wild) EXPECT_EQ(f.update_range(k++ / 30.0, z, 0.0), Status::GateRejected) << z;
  // THEN none was fused and the estimate is intact; the first true reading is a jump from the last
  // wild one (range_jump_m), the next is fused.
  EXPECT_EQ(f.counters().reinitializations, 0u);
  EXPECT_NEAR(f.d_m(), 0.5, 0.01);
  EXPECT_EQ(f.update_range(k++ / 30.0, 0.5, 0.0), Status::GateRejected);
  EXPECT_EQ(f.update_range(k++ / 30.0, 0.5, 0.0), Status::Ok);
}

TEST(HeaveFilter, ASpikeInsideTheGateIsRejectedAsAJumpFromThePreviousReading) {
  // GIVEN a filter that has seen no reading for 0.4 s (its sd(d) grown) after a spike
  // burst, the deck 0.5 m below
  HeaveFilter<double> f;
  int k = 0;
  for (; k <= 90; ++k) ASSERT_EQ(f.update_range(k / 30.0, 0.5, 0.0), Status::Ok);
  EXPECT_EQ(f.update_range(k++ / 30.0, 2.5, 0.0), Status::GateRejected);  // wild
  k += 12;
  // WHEN a spike lands 0.12 m from the deck
  HeaveFilter<double> off = f;
  HeaveFilterParams<double> q = off.params();
  q.range_jump_m = 0.0;
  q.range_confirm_nis = 0.0;  // (nor the confirmation, next test)
  ASSERT_EQ(off.set_params(q), Status::Ok);
  const Status gated = off.update_range(k / 30.0, 0.62, 0.0);
  // THEN without the jump check the gate takes it (the NIS is under 16) and the estimate moves
  ASSERT_EQ(gated, Status::Ok) << "precondition: the spike must be inside the gate";
  EXPECT_GT(off.d_m(), 0.53);
  // and with it the reading is rejected as a jump (2.5 m -> 0.62 m in 0.43 s), nothing fused,
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.update_range(k / 30.0, 0.62, 0.0), Status::GateRejected);
  EXPECT_EQ(f.counters().range_jumps, 2u);
  EXPECT_NEAR(f.d_m(), before.d_m(), 0.02);
  EXPECT_EQ(f.last_range_time(), before.last_range_time());
  // the filter predicted to the stamp, and the next true reading (consistent with 0.62) is fused.
  EXPECT_DOUBLE_EQ(f.time(), k / 30.0);
  ++k;
  EXPECT_EQ(f.update_range(k / 30.0, 0.5, 0.0), Status::Ok);
  EXPECT_NEAR(f.d_m(), 0.5, 0.01);
}

TEST(HeaveFilter, ASurprisingReadingAfterAGapWaitsForTheNextToConfirmIt) {
  // GIVEN a filter that has followed a deck 0.30 m below at 30 Hz, then seen no reading for 0.2 s
  // (a dropout burst: its sd(d) has grown)
  HeaveFilter<double> f;
  int k = 0;
  for (; k <= 90; ++k) ASSERT_EQ(f.update_range(k / 30.0, 0.30, 0.0), Status::Ok);
  k += 5;
  // WHEN a wrong echo lands 6 cm off: no jump from the last reading (0.2 s before), inside the NIS gate
  HeaveFilter<double> off = f;
  HeaveFilterParams<double> q = off.params();
  q.range_confirm_nis = 0.0;
  ASSERT_EQ(off.set_params(q), Status::Ok);
  ASSERT_EQ(off.update_range(k / 30.0, 0.36, 0.0), Status::Ok) << "precondition: inside the gate";
  ASSERT_GT(off.last_nis(), f.params().range_confirm_nis) << "precondition: a surprising reading";
  // THEN without the confirmation it is fused and moves the estimate 4 cm toward it,
  EXPECT_GT(off.d_m(), 0.335);
  // with it the reading is rejected, unconfirmed (the previous reading is older than
  // range_confirm_window_s), the estimate is not moved,
  EXPECT_EQ(f.update_range(k / 30.0, 0.36, 0.0), Status::GateRejected);
  EXPECT_EQ(f.counters().range_unconfirmed, 1u);
  EXPECT_EQ(f.counters().range_jumps, 0u);
  EXPECT_NEAR(f.d_m(), 0.30, 1e-3);
  // AND the next true reading is fused.
  HeaveFilter<double> real = f;
  EXPECT_EQ(f.update_range((k + 1) / 30.0, 0.30, 0.0), Status::Ok);
  EXPECT_NEAR(f.d_m(), 0.30, 2e-3);
  // AND when the deck really is 6 cm lower, the second reading there confirms the first and is fused.
  EXPECT_EQ(real.update_range((k + 1) / 30.0, 0.36, 0.0), Status::Ok);
  EXPECT_GT(real.d_m(), 0.335);
  EXPECT_EQ(real.counters().range_unconfirmed, 1u);
}

TEST(HeaveFilter, ConsecutiveReadingsConfirmEachOtherOnlyWithinTheirNoise) {
  // GIVEN a filter following a deck 0.30 m below at 30 Hz
  HeaveFilter<double> f;
  int k = 0;
  for (; k <= 90; ++k) ASSERT_EQ(f.update_range(k / 30.0, 0.30, 0.0), Status::Ok);
  // WHEN one reading is missing and the next is 4 cm off (NIS above range_confirm_nis, inside the gate)
  k += 1;
  HeaveFilter<double> near = f;
  const Status s = near.update_range(k / 30.0, 0.34, 0.0);
  // THEN the reading 67 ms before confirms it: 4 cm is within range_confirm_sd (5) sds of their
  // difference (1.4 cm from the two readings' noise, 0.6 cm from the relative velocity's sd over 67 ms)
  ASSERT_GT(near.last_nis(), near.params().range_confirm_nis) << "precondition: a surprising reading";
  EXPECT_EQ(s, Status::Ok);
  EXPECT_EQ(near.counters().range_unconfirmed, 0u);
}

TEST(HeaveFilter, TheConfirmationExpectsTheChangeTheRelativeVelocityPredicts) {
  // GIVEN a filter that has followed the vehicle descending toward the deck at 1 m/s for 2 s, at 30 Hz
  HeaveFilter<double> f;
  const double v = 1.0;
  const auto d_true = [v](double t) { return 2.6 - v * t; };
  int k = 0;
  for (; k <= 60; ++k) ASSERT_EQ(f.update_range(k / 30.0, d_true(k / 30.0), 0.0), Status::Ok);
  ASSERT_NEAR(f.v_rel_z_mps(), v, 0.05) << "precondition: the descent is tracked";
  // WHEN one reading is missing and the next is 4 cm closer than the descent predicts
  // (NIS above range_confirm_nis, inside the gate)
  k += 1;
  const double t = k / 30.0;
  HeaveFilter<double> near = f;
  const Status s = near.update_range(t, d_true(t) - 0.04, 0.0);
  ASSERT_GT(near.last_nis(), near.params().range_confirm_nis) << "precondition: a surprising reading";
  // THEN the reading 67 ms before confirms it: the 10.7 cm they differ by is 6.7 cm of descent
  // (v_rel dt) and 4 cm, within range_confirm_sd (5) sds (1.5 cm) of the predicted change; the
  // predicted change taken with the wrong sign (+6.7 cm) would be 17 cm off and refuse it
  EXPECT_EQ(s, Status::Ok);
  EXPECT_EQ(near.counters().range_unconfirmed, 0u);
}

// A filter that has held a steady 0.5 m for 2 s at 30 Hz, then heard nothing for 0.3 s: its distance
// and velocity are uncertain enough for a wrong echo 7 cm off to pass the gate and the confirmation.
static HeaveFilter<double> steady_then_silent(const HeaveFilterParams<double>& q = {}) {
  HeaveFilter<double> f(q);
  for (int k = 0; k <= 60; ++k) EXPECT_EQ(f.update_range(k / 30.0, 0.5, 0.0), Status::Ok);
  return f;
}

// On such a filter: a reading echo_m at 2.3 s (it must pass the gate), then next_m one reading later;
// the later one's status.
static Status echo_then(HeaveFilter<double>& f, double echo_m, double next_m) {
  EXPECT_EQ(f.update_range(2.3, echo_m, 0.0), Status::Ok) << "precondition: the echo passes the gate";
  return f.update_range(2.3 + 1.0 / 30.0, next_m, 0.0);
}

TEST(HeaveFilter, AWrongEchoTheNextReadingContradictsIsRetracted) {
  // GIVEN a filter after a 0.3-s silence, and its twin
  HeaveFilter<double> f = steady_then_silent();
  HeaveFilter<double> twin = f;
  const double t_echo = 2.3, t_next = t_echo + 1.0 / 30.0;
  // WHEN a wrong echo 7 cm beyond the true 0.5 m is fused
  ASSERT_EQ(f.update_range(t_echo, 0.57, 0.0), Status::Ok) << "precondition: the echo passes the gate";
  ASSERT_GT(std::abs(f.v_rel_z_mps()), 0.2) << "precondition: it turned the relative velocity";
  // AND the next reading is the true distance again, which the gate refuses with the echo in the state
  const Status s = f.update_range(t_next, 0.5, 0.0);
  // THEN the echo is retracted and the true reading fused: the state is the twin's, which never heard
  // the echo, to round-off
  ASSERT_EQ(twin.update_range(t_next, 0.5, 0.0), Status::Ok);
  EXPECT_EQ(s, Status::Ok);
  EXPECT_EQ(f.counters().range_retracted, 1u);
  EXPECT_NEAR(f.d_m(), twin.d_m(), 1e-9);
  EXPECT_NEAR(f.v_rel_z_mps(), twin.v_rel_z_mps(), 1e-9);
  EXPECT_NEAR(f.a_deck_z_mps2(), twin.a_deck_z_mps2(), 1e-9);
  EXPECT_LT((f.covariance() - twin.covariance()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(f.last_range_time(), t_next);
  // AND without the retraction the true reading is refused and the echo's velocity stays
  HeaveFilterParams<double> off;
  off.range_retract_window_s = 0.0;
  HeaveFilter<double> g = steady_then_silent(off);
  EXPECT_EQ(echo_then(g, 0.57, 0.5), Status::GateRejected);
  EXPECT_EQ(g.counters().range_retracted, 0u);
  EXPECT_GT(std::abs(g.v_rel_z_mps()), 0.2);
}

TEST(HeaveFilter, OnlyTheNewestFusionIsRetractedAndOnlyWithinItsWindow) {
  const double t_echo = 2.3, t_next = t_echo + 1.0 / 30.0;
  // GIVEN the echo of the test above, WHEN a vision distance is fused between it and the true reading
  {
    HeaveFilterParams<double> q;
    q.vision_when_range_fresh = true;  // (else the fresh range reading supersedes vision)
    HeaveFilter<double> f = steady_then_silent(q);
    ASSERT_EQ(f.update_range(t_echo, 0.57, 0.0), Status::Ok);
    ASSERT_EQ(f.update_vision(t_echo + 0.01, 0.56, 0.05), Status::Ok);
    // THEN the echo is no longer the newest fusion: nothing is retracted
    EXPECT_EQ(f.update_range(t_next, 0.5, 0.0), Status::GateRejected);
    EXPECT_EQ(f.counters().range_retracted, 0u);
  }
  // WHEN the true reading comes after the window (shorter here than the reading period)
  {
    HeaveFilterParams<double> q;
    q.range_retract_window_s = 0.02;
    HeaveFilter<double> f = steady_then_silent(q);
    // THEN the echo stands
    EXPECT_EQ(echo_then(f, 0.57, 0.5), Status::GateRejected);
    EXPECT_EQ(f.counters().range_retracted, 0u);
  }
  // WHEN, after a reading 4 cm beyond the steady distance, the next one is 5 cm short of it: refused
  // by the gate, and inside the gate of the state without the first (NIS about 4), but explained by it
  // worse than the first was (NIS 2.5)
  {
    HeaveFilter<double> f = steady_then_silent();
    // THEN which of the two is the wrong echo is not decided for the later one: it is refused, and
    // the first stays
    EXPECT_EQ(echo_then(f, 0.54, 0.45), Status::GateRejected);
    EXPECT_EQ(f.counters().range_retracted, 0u);
    EXPECT_EQ(f.last_range_time(), t_echo);
    // AND one 4 cm short, explained better than the first, replaces it
    HeaveFilter<double> g = steady_then_silent();
    EXPECT_EQ(echo_then(g, 0.54, 0.46), Status::Ok);
    EXPECT_EQ(g.counters().range_retracted, 1u);
  }
  // WHEN the deck-acceleration model changes between the echo and the true reading
  {
    HeaveFilter<double> f = steady_then_silent();
    ASSERT_EQ(f.update_range(t_echo, 0.57, 0.0), Status::Ok);
    HeaveFilterParams<double> q = f.params();
    q.deck_accel_model = DeckAccelModel::SecondOrder;
    ASSERT_EQ(f.set_params(q), Status::Ok);
    // THEN the state without the echo, kept in the old model, is dropped: nothing is retracted
    EXPECT_EQ(f.update_range(t_next, 0.5, 0.0), Status::GateRejected);
    EXPECT_EQ(f.counters().range_retracted, 0u);
  }
  // WHEN the echo comes 0.95 s or 0.99 s into the silence (max_gap_s 1 s) and 0.1 m off, the true
  // reading one period later
  const auto late_echo = [](double t_late) {
    HeaveFilter<double> f = steady_then_silent();  // last reading at 2.0 s
    EXPECT_EQ(f.update_range(2.0 + t_late, 0.6, 0.0), Status::Ok);
    const Status s = f.update_range(2.0 + t_late + 1.0 / 30.0, 0.5, 0.0);
    return std::make_pair(s, f.counters().range_retracted);
  };
  // THEN the first is retracted; the second is not, since the state without it was last measured
  // more than max_gap_s before the true reading (a filter that never heard the echo would have
  // restarted on that reading instead): a retraction never bridges a gap
  EXPECT_EQ(late_echo(0.95), std::make_pair(Status::Ok, 1u));
  EXPECT_EQ(late_echo(0.99), std::make_pair(Status::GateRejected, 0u));
}

TEST(HeaveFilter, AnEstimateCopyPredictsAsTheFilterDoes) {
  // GIVEN a filter whose newest fusion is retractable (the echo of the tests above)
  HeaveFilter<double> f = steady_then_silent();
  ASSERT_EQ(f.update_range(2.3, 0.57, 0.0), Status::Ok);
  // WHEN it and its estimate copy are predicted 20 ms on
  HeaveFilter<double> copy = f.estimate_copy();
  ASSERT_EQ(f.predict(2.32, 0.3), Status::Ok);
  ASSERT_EQ(copy.predict(2.32, 0.3), Status::Ok);
  // THEN they hold the same estimate, to the bit
  EXPECT_EQ(copy.time(), f.time());
  EXPECT_TRUE(copy.state() == f.state());
  EXPECT_TRUE(copy.covariance() == f.covariance());
  EXPECT_EQ(copy.healthy(2.32), f.healthy(2.32));
  // AND only the filter itself can still retract the echo
  HeaveFilter<double> g = copy;
  EXPECT_EQ(f.update_range(2.3 + 1.0 / 30.0, 0.5, 0.0), Status::Ok);
  EXPECT_EQ(f.counters().range_retracted, 1u);
  EXPECT_EQ(g.update_range(2.3 + 1.0 / 30.0, 0.5, 0.0), Status::GateRejected);
}

TEST(HeaveFilter, TheJumpToleranceAllowsForTheNoiseOfFarReadings) {
  // GIVEN readings of a steady distance at 30 Hz with the noise the filter's model gives them
  // (range_sd_m, growing by range_sd_growth_beyond_trusted per metre beyond the trusted 0.75 m:
  // 1 cm near the deck, 7.8 cm at 3 m, as the simulated sensor has)
  const auto jump_fraction = [](double distance_m) {
    HeaveFilter<double> f;
    const HeaveFilterParams<double>& q = f.params();
    const double sd = q.range_sd_m + q.range_sd_growth_beyond_trusted * std::max(0.0, distance_m - q.range_trusted_max_m);
    sim::Rng rng(11);
    const int n = 3000;
    for (int k = 0; k < n; ++k) static_cast<void>(f.update_range(k / 30.0, rng.normal(distance_m, sd), 0.0));
    return static_cast<double>(f.counters().range_jumps) / n;
  };
  // WHEN they are fed to the filter
  const double at_0p5 = jump_fraction(0.5), at_1p5 = jump_fraction(1.5), at_3 = jump_fraction(3.0);
  std::printf("readings refused as jumps: 0.5 m %.4f, 1.5 m %.4f, 3 m %.4f\n", at_0p5, at_1p5, at_3);
  // THEN hardly any is refused as a jump, near or far (a fixed 0.1 m tolerance refused 21 % at 3 m,
  // where two readings differ by 11 cm sd)
  EXPECT_LT(at_0p5, 0.001);
  EXPECT_LT(at_1p5, 0.005);
  EXPECT_LT(at_3, 0.005);
  // AND a far spike is still one: 1.5 m off a steady 3 m, or 0.25 m off within the trusted range
  HeaveFilter<double> far, near;
  for (int k = 0; k < 30; ++k) {
    ASSERT_EQ(far.update_range(k / 30.0, 3.0, 0.0), Status::Ok);
    ASSERT_EQ(near.update_range(k / 30.0, 0.5, 0.0), Status::Ok);
  }
  const auto jumps = [](const HeaveFilter<double>& f) { return f.counters().range_jumps; };
  const auto far_before = jumps(far), near_before = jumps(near);
  EXPECT_EQ(far.update_range(1.0, 1.5, 0.0), Status::GateRejected);
  EXPECT_EQ(jumps(far), far_before + 1);
  EXPECT_EQ(near.update_range(1.0, 0.25, 0.0), Status::GateRejected);
  EXPECT_EQ(jumps(near), near_before + 1);
}

TYPED_TEST(HeaveFilterTyped, IrregularTimeSteps) {
  using Scalar = TypeParam;
  // GIVEN readings with 25-40 ms jitter of a 5 s heave and accel samples in between
  sim::Rng rng(7);
  HeaveFilter<Scalar> f;
  const double w = 2.0 * kPiD / 5.0, A = 0.1;
  double t = 0.0, se = 0.0;
  int n = 0;
  while (t < 40.0) {
    const double t_acc = t + rng.uniform(0.001, 0.02);
    t += rng.uniform(0.025, 0.040);
    if (t_acc < t) {
      const bool was_initialized = f.initialized();
      const Status sp = f.predict(t_acc, Scalar(0));
      ASSERT_EQ(sp, was_initialized ? Status::Ok : Status::NotInitialized);
    }
    const double d = 0.5 + A * std::sin(w * t);
    const Status s = f.update_range(t, static_cast<Scalar>(d + 0.01 * rng.normal()), Scalar(0));
    ASSERT_TRUE(accepted(s)) << to_string(s);
    if (t > 5.0) {
      const double ev = static_cast<double>(f.v_rel_z_mps()) + A * w * std::cos(w * t);
      se += ev * ev;
      ++n;
    }
  }
  // THEN the filter tracks as well as at a fixed rate.
  const double rmse = std::sqrt(se / n);
  std::printf("  irregular dt 25-40 ms (%s): rmse_v %.4f m/s\n", sizeof(Scalar) == 4 ? "float" : "double", rmse);
  EXPECT_LT(rmse, 0.04);
  EXPECT_EQ(f.counters().range_rejected, 0u);
}

TYPED_TEST(HeaveFilterTyped, LongGapDropsTheStateAndRestarts) {
  using Scalar = TypeParam;
  HeaveFilter<Scalar> f;
  for (int k = 0; k <= 30; ++k) ASSERT_EQ(f.update_range(k / 30.0, Scalar(0.5), Scalar(0)), Status::Ok);
  // GIVEN no reading for longer than max_gap_s WHEN a reading arrives THEN the filter restarts on it
  const TimeS t1 = 1.0 + f.params().max_gap_s + 0.1;
  EXPECT_EQ(f.update_range(t1, Scalar(0.7), Scalar(0)), Status::TimeGap);
  EXPECT_TRUE(f.initialized());
  EXPECT_EQ(f.d_m(), Scalar(0.7));
  EXPECT_EQ(f.v_rel_z_mps(), Scalar(0));
  EXPECT_EQ(f.last_accepted_time(), t1);
  EXPECT_EQ(f.counters().reinitializations, 1u);
  // GIVEN the autopilot keeps predicting past the gap THEN the state is dropped
  EXPECT_EQ(f.predict(t1 + 0.5, Scalar(0)), Status::Ok);
  EXPECT_EQ(f.predict(t1 + f.params().max_gap_s + 0.01, Scalar(0)), Status::TimeGap);
  EXPECT_FALSE(f.initialized());
  EXPECT_EQ(f.predict(t1 + 2.0, Scalar(0)), Status::NotInitialized);
  EXPECT_EQ(f.update_range(t1 + 2.1, Scalar(0.6), Scalar(0)), Status::Ok);
  EXPECT_TRUE(f.initialized());
}

TYPED_TEST(HeaveFilterTyped, HealthFlag) {
  using Scalar = TypeParam;
  HeaveFilter<Scalar> f;
  EXPECT_FALSE(f.healthy(0.0));  // not initialised
  ASSERT_EQ(f.update_range(0.0, Scalar(0.5), Scalar(0)), Status::Ok);
  EXPECT_FALSE(f.healthy(0.0));  // v_rel unknown yet
  int k = 1;
  for (; k <= 60; ++k) ASSERT_EQ(f.update_range(k / 30.0, Scalar(0.5), Scalar(0)), Status::Ok);
  EXPECT_TRUE(f.healthy(2.0));
  EXPECT_TRUE(f.healthy(2.0 + 0.15));
  EXPECT_FALSE(f.healthy(2.0 + f.params().healthy_range_age_s + 0.01));  // range stale
  EXPECT_FALSE(f.healthy(1.9));  // asked before the last reading
  EXPECT_FALSE(f.healthy(nan_d()));
  // Vision alone keeps the filter going but not healthy for compensation.
  for (int i = 1; i <= 20; ++i) EXPECT_TRUE(accepted(f.update_vision(2.0 + 0.05 * i + 0.2, Scalar(0.5), Scalar(0.05))));
  EXPECT_FALSE(f.healthy(3.2));
  f.reset();
  EXPECT_FALSE(f.initialized());
  EXPECT_FALSE(f.healthy(3.2));
  EXPECT_EQ(f.counters().range_accepted, 0u);
}

TYPED_TEST(HeaveFilterTyped, CovarianceStaysSymmetricPositiveDefinite) {
  using Scalar = TypeParam;
  for (const DeckAccelModel model : {DeckAccelModel::Singer, DeckAccelModel::SecondOrder}) {
    SCOPED_TRACE(model == DeckAccelModel::Singer ? "Singer" : "SecondOrder");
    sim::Rng rng(11);
    HeaveFilterParams<Scalar> params;
    params.deck_accel_model = model;
    HeaveFilter<Scalar> f(params);
    double t = 0.0;
    for (int k = 0; k < 20000; ++k) {
      t += rng.uniform(0.005, 0.05);
      if (rng.bernoulli(0.7)) {
        (void)f.predict(t, static_cast<Scalar>(0.2 * rng.normal()));
      } else if (rng.bernoulli(0.9)) {
        (void)f.update_range(t, static_cast<Scalar>(0.5 + 0.1 * std::sin(t) + 0.01 * rng.normal()),
                             static_cast<Scalar>(0.1 * rng.normal()));
      } else {
        (void)f.update_vision(t, static_cast<Scalar>(0.5 + 0.1 * std::sin(t)), Scalar(0.05));
      }
      if (k % 997 == 0 && f.initialized()) {
        const auto& P = f.covariance();
        ASSERT_EQ(P, P.transpose()) << "exactly symmetric";
        ASSERT_TRUE(f.state().allFinite());
        if (model == DeckAccelModel::Singer) {
          // the Singer model's fourth state (the acceleration's rate) is identically 0: its row and column too
          ASSERT_TRUE(P.row(3).isZero() && P.col(3).isZero() && f.state()(3) == Scalar(0)) << P;
          Eigen::LLT<Mat3<Scalar>> llt(P.template topLeftCorner<3, 3>());
          ASSERT_EQ(llt.info(), Eigen::Success) << P;
        } else {
          Eigen::LLT<typename HeaveFilter<Scalar>::Covariance> llt(P);
          ASSERT_EQ(llt.info(), Eigen::Success) << P;
        }
      }
    }
    EXPECT_TRUE(f.initialized());
  }
}

TYPED_TEST(HeaveFilterTyped, GarbageInputsNeverProduceANonFiniteEstimate) {
  using Scalar = TypeParam;
  // GIVEN a stream of mostly-plausible inputs mixed with NaN, Inf, huge, negative and jumbled stamps
  sim::Rng rng(13);
  HeaveFilter<Scalar> f;
  const double specials[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(), 1e30, -1e30, 0.0, -1.0, 1e-30};
  const auto pick = [&](double plausible) {
    return rng.bernoulli(0.1) ? specials[rng.below(8)] : plausible;
  };
  // (Stamps: NaN, +-Inf or a step back; a finite stamp far in the future would be taken as a clock
  // jump and make every later stamp out of order, which is the documented contract.)
  const double bad_stamps[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                               -std::numeric_limits<double>::infinity()};
  double t = 0.0;
  for (int k = 0; k < 20000; ++k) {
    t += rng.uniform(-0.01, 0.05);
    const std::uint64_t which = rng.below(40);
    const double tt = which < 4 ? (which == 3 ? t - 1.0 : bad_stamps[which]) : t;
    switch (rng.below(3)) {
      case 0: (void)f.predict(tt, static_cast<Scalar>(pick(rng.normal()))); break;
      case 1: (void)f.update_range(tt, static_cast<Scalar>(pick(rng.uniform(0.0, 5.0))),
                                   static_cast<Scalar>(pick(0.2 * rng.normal()))); break;
      default: (void)f.update_vision(tt, static_cast<Scalar>(pick(rng.uniform(0.0, 10.0))),
                                     static_cast<Scalar>(pick(rng.uniform(0.0, 0.2)))); break;
    }
    // THEN the estimate is always finite and P symmetric
    ASSERT_TRUE(f.state().allFinite()) << k;
    ASSERT_TRUE(f.covariance().allFinite()) << k;
    ASSERT_EQ(f.covariance(), f.covariance().transpose()) << k;
  }
  EXPECT_GT(f.counters().invalid_inputs, 1000u);
  EXPECT_GT(f.counters().range_accepted + f.counters().vision_accepted, 100u);
}

TYPED_TEST(HeaveFilterTyped, NoAllocationInPredictAndUpdate) {
  using Scalar = TypeParam;
  HeaveFilter<Scalar> f;
  (void)f.update_range(0.0, Scalar(0.5), Scalar(0));
  test::NoAllocScope guard;
  Status s = Status::Ok;
  for (int k = 1; k < 200; ++k) {
    s = f.predict(k / 30.0 - 0.01, Scalar(0.1));
    s = f.update_range(k / 30.0, Scalar(0.5), Scalar(0.05));
    s = f.update_range(k / 30.0 + 0.001, Scalar(1.5), Scalar(0));  // a spike
  }
  s = f.update_vision(6.9, Scalar(0.5), Scalar(0.05));  // range stale by then: fused
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_TRUE(accepted(s));
}

// The exact discretisation of x' = A x + w (white w of PSD GQG) over dt, by Van Loan's matrix exponential
// (Eigen's, independent of the filter's own expm()).
template <int N>
void van_loan(const Eigen::Matrix<double, N, N>& A, const Eigen::Matrix<double, N, N>& GQG, double dt,
              Eigen::Matrix<double, N, N>& F, Eigen::Matrix<double, N, N>& Q) {
  Eigen::Matrix<double, 2 * N, 2 * N> M = Eigen::Matrix<double, 2 * N, 2 * N>::Zero();
  M.template topLeftCorner<N, N>() = -A;
  M.template topRightCorner<N, N>() = GQG;
  M.template bottomRightCorner<N, N>() = A.transpose();
  const Eigen::Matrix<double, 2 * N, 2 * N> E = (M * dt).exp();
  F = E.template bottomRightCorner<N, N>().transpose();
  Q = F * E.template topRightCorner<N, N>();
}

TEST(HeaveFilter, PredictionMatchesTheMatrixExponential) {
  // GIVEN a filter initialised on one reading, WHEN it predicts dt ahead with a known acceleration u,
  // THEN x and P equal the exact discretisation (Van Loan's matrix exponential) of the model.
  const HeaveFilterParams<double> p;
  const double beta = 1.0 / p.deck_accel_tau_s;
  const double q_a = 2.0 * p.deck_accel_sd_mps2 * p.deck_accel_sd_mps2 * beta;
  Eigen::Matrix3d A;
  A << 0, -1, 0, 0, 0, -1, 0, 0, -beta;
  Eigen::Matrix3d GQG = Eigen::Vector3d(0.0, p.accel_noise_psd, q_a).asDiagonal();
  for (const double dt : {0.001, 1.0 / 30.0, 0.2, 0.9}) {
    HeaveFilter<double> f;
    ASSERT_EQ(f.update_range(10.0, 0.6, 0.0), Status::Ok);
    const Eigen::Vector3d x0 = f.state().head<3>();
    const Eigen::Matrix3d P0 = f.covariance().topLeftCorner<3, 3>();
    const double u = 0.7;
    ASSERT_EQ(f.predict(10.0 + dt, u), Status::Ok);
    Eigen::Matrix3d F, Q;
    van_loan(A, GQG, dt, F, Q);
    const Eigen::Vector3d b(-0.5 * dt * dt * u, dt * u, 0.0);
    EXPECT_TRUE(test::matrices_near(Eigen::Vector3d(f.state().head<3>()), F * x0 + b, 1e-12)) << "dt " << dt;
    const Eigen::Matrix3d P_ref = F * P0 * F.transpose() + Q;
    EXPECT_TRUE(test::matrices_near(Eigen::Matrix3d(f.covariance().topLeftCorner<3, 3>()), P_ref, 1e-9 * P_ref.norm()))
        << "dt " << dt;
    EXPECT_EQ(f.state()(3), 0.0);
    EXPECT_TRUE(f.covariance().row(3).isZero() && f.covariance().col(3).isZero());
  }
}

TEST(HeaveFilter, SecondOrderPredictionMatchesTheMatrixExponential) {
  // GIVEN the second-order deck acceleration model, initialised on one reading and nudged off zero
  // WHEN it predicts over dt with a vehicle acceleration u
  // THEN x and P equal the exact discretisation of the 4-state model (Eigen's matrix exponential).
  HeaveFilterParams<double> p;
  p.deck_accel_model = DeckAccelModel::SecondOrder;
  const double w0 = 2.0 * kPi<double> * p.deck_accel_freq_hz, zeta = p.deck_accel_damping;
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  A(0, 1) = -1;
  A(1, 2) = -1;
  A(2, 3) = 1;
  A(3, 2) = -w0 * w0;
  A(3, 3) = -2.0 * zeta * w0;
  const Eigen::Matrix4d GQG =
      Eigen::Vector4d(0.0, p.accel_noise_psd, 0.0, 4.0 * zeta * w0 * w0 * w0 * p.deck_accel_sd_mps2 * p.deck_accel_sd_mps2)
          .asDiagonal();
  for (const double dt : {0.001, 1.0 / 30.0, 0.2, 0.9}) {
    HeaveFilter<double> f(p);
    ASSERT_EQ(f.update_range(10.0, 0.6, 0.0), Status::Ok);
    // some velocity, acceleration and rate in the state (no vehicle acceleration held: u below is the input alone)
    ASSERT_EQ(f.predict(10.1, std::numeric_limits<double>::quiet_NaN()), Status::Ok);
    ASSERT_EQ(f.update_range(10.1, 0.58, 0.0), Status::Ok);
    const Eigen::Vector4d x0 = f.state();
    const Eigen::Matrix4d P0 = f.covariance();
    const double u = 0.7;
    ASSERT_EQ(f.predict(10.1 + dt, u), Status::Ok);
    Eigen::Matrix4d F, Q;
    van_loan(A, GQG, dt, F, Q);
    const Eigen::Vector4d b(-0.5 * dt * dt * u, dt * u, 0.0, 0.0);  // u drives v_rel alone
    EXPECT_TRUE(test::matrices_near(Eigen::Vector4d(f.state()), F * x0 + b, 1e-12)) << "dt " << dt;
    const Eigen::Matrix4d P_ref = F * P0 * F.transpose() + Q;
    EXPECT_TRUE(test::matrices_near(Eigen::Matrix4d(f.covariance()), P_ref, 1e-9 * P_ref.norm())) << "dt " << dt;
  }
}

TEST(HeaveFilter, SecondOrderModelReachesItsStationaryVariances) {
  // GIVEN the second-order model, initialised, and no measurement for 55 s
  // WHEN it predicts in 0.1-s steps
  // THEN the deck acceleration's variance tends to sd^2 and its rate's to w0^2 sd^2, uncorrelated: the
  // process noise has the size the Params promise (independent of any discretisation reference).
  HeaveFilterParams<double> p;
  p.deck_accel_model = DeckAccelModel::SecondOrder;
  p.deck_accel_sd_mps2 = 0.7;
  p.max_gap_s = 60.0;
  HeaveFilter<double> f(p);
  ASSERT_EQ(f.update_range(0.0, 0.6, 0.0), Status::Ok);
  for (int k = 1; k <= 550; ++k) ASSERT_EQ(f.predict(0.1 * k, 0.0), Status::Ok) << k;
  const double w0 = 2.0 * kPi<double> * p.deck_accel_freq_hz, var_a = 0.7 * 0.7;
  EXPECT_NEAR(f.covariance()(2, 2), var_a, 1e-6 * var_a);
  EXPECT_NEAR(f.covariance()(3, 3), w0 * w0 * var_a, 1e-6 * w0 * w0 * var_a);
  EXPECT_NEAR(f.covariance()(2, 3), 0.0, 1e-6 * w0 * var_a);
}

TYPED_TEST(HeaveFilterTyped, SecondOrderModelStaysPositiveSemiDefiniteAtTheValidatedExtremes) {
  // GIVEN the second-order model at the corners of its validated Params (10 Hz, damping 10 or 0.05,
  // sd 100 m/s^2; slow and tiny ones too), readings every 0.25 s or 1/30 s, predictions in between
  // WHEN it runs 300 cycles
  // THEN no call answers NonFinite and the covariance stays symmetric positive semi-definite (its
  // smallest eigenvalue within round-off of zero) with a finite state. (A Van Loan exponential scaled by
  // the process noise instead of the dynamics lost F and Q here: the review of 2026-12-22.)
  using Scalar = TypeParam;
  struct Corner {
    double freq_hz, damping, sd;
  };
  const Corner corners[] = {{10, 10, 100}, {10, 0.05, 100}, {10, 1, 100}, {3, 2, 1}, {0.6, 10, 1}, {1e-3, 0.05, 1e-3}};
  const double tol = sizeof(Scalar) == 4 ? 1e-4 : 1e-9;
  for (const Corner& c : corners) {
    for (const double period : {0.25, 1.0 / 30.0}) {
      SCOPED_TRACE(::testing::Message() << c.freq_hz << " Hz, damping " << c.damping << ", sd " << c.sd << ", period "
                                        << period);
      HeaveFilterParams<Scalar> p;
      p.deck_accel_model = DeckAccelModel::SecondOrder;
      p.deck_accel_freq_hz = Scalar(c.freq_hz);
      p.deck_accel_damping = Scalar(c.damping);
      p.deck_accel_sd_mps2 = Scalar(c.sd);
      ASSERT_EQ(p.validate(), nullptr);
      HeaveFilter<Scalar> f(p);
      sim::Rng rng(3);
      for (int k = 0; k < 300; ++k) {
        const double t = 1.0 + k * period;
        ASSERT_NE(f.predict(t - 0.5 * period, static_cast<Scalar>(0.1 * rng.normal())), Status::NonFinite) << k;
        const Scalar z = static_cast<Scalar>(0.6 + 0.05 * std::sin(t) + 0.01 * rng.normal());
        ASSERT_NE(f.update_range(t, z, Scalar(0)), Status::NonFinite) << k;
        ASSERT_TRUE(f.initialized()) << k;
        const auto& P = f.covariance();
        ASSERT_TRUE(f.state().allFinite() && P.allFinite()) << k;
        ASSERT_EQ(P, P.transpose()) << k;
        const Eigen::SelfAdjointEigenSolver<typename HeaveFilter<Scalar>::Covariance> es(P, Eigen::EigenvaluesOnly);
        ASSERT_GE(static_cast<double>(es.eigenvalues().minCoeff()),
                  -tol * static_cast<double>(P.cwiseAbs().maxCoeff())) << k << "\n" << P;
      }
      EXPECT_GT(f.counters().range_accepted, 200u);
    }
  }
}

TEST(HeaveFilter, ChangingTheDeckAccelerationModelResetsTheRateState) {
  // GIVEN a running second-order filter
  // WHEN set_params switches it to Singer, then back
  // THEN Singer's rate state and its covariances are zero, and back on SecondOrder the rate's variance
  // is its stationary value, uncorrelated; the distance and velocity estimates are kept.
  HeaveFilterParams<double> so;
  so.deck_accel_model = DeckAccelModel::SecondOrder;
  HeaveFilter<double> f(so);
  for (int k = 0; k < 60; ++k) ASSERT_TRUE(accepted(f.update_range(k / 30.0, 0.6 + 0.05 * std::sin(k / 10.0), 0.0)));
  ASSERT_NE(f.state()(3), 0.0);
  const double d = f.d_m(), v = f.v_rel_z_mps();
  HeaveFilterParams<double> singer = so;
  singer.deck_accel_model = DeckAccelModel::Singer;
  ASSERT_EQ(f.set_params(singer), Status::Ok);
  EXPECT_EQ(f.state()(3), 0.0);
  EXPECT_TRUE(f.covariance().row(3).isZero() && f.covariance().col(3).isZero());
  EXPECT_EQ(f.d_m(), d);
  EXPECT_EQ(f.v_rel_z_mps(), v);
  ASSERT_EQ(f.set_params(so), Status::Ok);
  const double w0 = 2.0 * kPi<double> * so.deck_accel_freq_hz;
  EXPECT_DOUBLE_EQ(f.covariance()(3, 3), w0 * w0 * so.deck_accel_sd_mps2 * so.deck_accel_sd_mps2);
  EXPECT_EQ(f.covariance()(2, 3), 0.0);
}

TEST(HeaveFilter, SecondOrderModelFollowsABandLimitedDeckAccelerationBetter) {
  // GIVEN a deck whose acceleration is band-limited (five waves of 0.15-0.8 Hz, 0.89 m/s^2 sd: the
  // simulated catamaran's at sea state 3), read at 30 Hz with 1 cm noise by a sensor held still above it
  // WHEN the Singer filter (the controller's tuning: 1 m/s^2, 0.3 s) and the second-order one (the same
  // sd, the default 0.6 Hz and 0.4) run on the same readings
  // THEN the second-order model's acceleration and velocity errors are the smaller: by at least 10 %
  // and 5 % (measured: 0.61 -> 0.48 m/s^2, 0.083 -> 0.071 m/s).
  const double f_hz[5] = {0.15, 0.25, 0.4, 0.55, 0.8}, amp_m[5] = {0.24, 0.20, 0.10, 0.06, 0.024};
  const double ph[5] = {0.3, 1.9, 4.0, 2.2, 5.1};
  const auto deck = [&](double t, double& z, double& v, double& a) {
    z = v = a = 0.0;
    for (int i = 0; i < 5; ++i) {
      const double w = 2.0 * kPi<double> * f_hz[i];
      z += amp_m[i] * std::sin(w * t + ph[i]);
      v += amp_m[i] * w * std::cos(w * t + ph[i]);
      a -= amp_m[i] * w * w * std::sin(w * t + ph[i]);
    }
  };
  HeaveFilterParams<double> singer;  // the controller's tuning (LandingParams::default_heave)
  singer.deck_accel_sd_mps2 = 1.0;
  singer.deck_accel_tau_s = 0.3;
  HeaveFilterParams<double> second = singer;
  second.deck_accel_model = DeckAccelModel::SecondOrder;
  HeaveFilter<double> fs(singer), f2(second);
  sim::Rng rng(7);
  double sa_s = 0, sa_2 = 0, sv_s = 0, sv_2 = 0, sa_true = 0;
  int n = 0;
  for (int k = 0; k < 30 * 300; ++k) {
    const double t = k / 30.0;
    double z, v, a;
    deck(t, z, v, a);
    const double reading = 0.8 + z + 0.01 * rng.normal();  // NED: the deck down at 0.8 m
    ASSERT_TRUE(accepted(fs.update_range(t, reading, 0.0)) || k == 0);
    ASSERT_TRUE(accepted(f2.update_range(t, reading, 0.0)) || k == 0);
    if (t < 30.0) continue;
    // the sensor is still: v_rel = -v_deck, and the acceleration state is the deck's
    sv_s += std::pow(fs.v_rel_z_mps() + v, 2);
    sv_2 += std::pow(f2.v_rel_z_mps() + v, 2);
    sa_s += std::pow(fs.a_deck_z_mps2() - a, 2);
    sa_2 += std::pow(f2.a_deck_z_mps2() - a, 2);
    sa_true += a * a;
    ++n;
  }
  const double ea_s = std::sqrt(sa_s / n), ea_2 = std::sqrt(sa_2 / n), ev_s = std::sqrt(sv_s / n), ev_2 = std::sqrt(sv_2 / n);
  std::printf("  deck accel sd %.3f m/s^2; accel rms error Singer %.3f, second-order %.3f; velocity %.4f, %.4f m/s\n",
              std::sqrt(sa_true / n), ea_s, ea_2, ev_s, ev_2);
  EXPECT_LT(ea_2, 0.9 * ea_s);
  EXPECT_LT(ev_2, 0.95 * ev_s);
  EXPECT_LT(ea_2, 0.6 * std::sqrt(sa_true / n));  // and it is an estimate, not noise
}

TEST(HeaveFilter, TiltCorrectionFollowsTheSensorModel) {
  // GIVEN a vehicle 0.5 m above a level deck, tilted 0.2 rad
  const double h = 0.5, tilt = 0.2;
  HeaveFilterParams<double> p;
  p.range_tilt_model = RangeTiltModel::Boresight;  // the reading is along the axis: h / cos(tilt)
  HeaveFilter<double> narrow(p);
  p.range_tilt_model = RangeTiltModel::NearestEcho;  // sonar: the first echo is the perpendicular
  HeaveFilter<double> sonar(p);
  for (int k = 0; k < 60; ++k) {
    ASSERT_EQ(narrow.update_range(k / 30.0, h / std::cos(tilt), tilt), Status::Ok);
    ASSERT_EQ(sonar.update_range(k / 30.0, h, tilt), Status::Ok);
  }
  // THEN both estimate the vertical distance
  EXPECT_NEAR(narrow.d_m(), h, 1e-4);
  EXPECT_NEAR(sonar.d_m(), h, 1e-4);
}

TEST(HeaveFilter, BeyondTrustedRangeIsUsedWithGrownNoiseOrRefused) {
  HeaveFilter<double> used;
  ASSERT_EQ(used.update_range(0.0, 1.5, 0.0), Status::Ok);
  const double sd = 0.01 + 0.03 * (1.5 - 0.75);
  EXPECT_NEAR(used.sd_d_m(), sd, 1e-12);
  HeaveFilterParams<double> p;
  p.range_use_beyond_trusted = false;
  HeaveFilter<double> refused(p);
  EXPECT_EQ(refused.update_range(0.0, 1.5, 0.0), Status::OutOfRange);
  EXPECT_FALSE(refused.initialized());
  EXPECT_EQ(refused.update_range(0.1, 0.7, 0.0), Status::Ok);
}

TEST(HeaveFilter, VisionAboveTheTrustedRangeAndItsHandOverToRange) {
  // GIVEN a vehicle descending at 0.2 m/s from 1.5 m with vision only (range readings missing)
  HeaveFilter<double> f;
  const auto d = [](double t) { return 1.5 - 0.2 * t; };
  int k = 0;
  for (; k < 80; ++k) {
    const Status s = f.update_vision(k * 0.05, d(k * 0.05), 0.03);
    ASSERT_TRUE(accepted(s)) << to_string(s) << " at " << k;
  }
  // THEN vision alone estimates the descent rate, but is not healthy for compensation
  EXPECT_NEAR(f.v_rel_z_mps(), 0.2, 0.05);
  EXPECT_FALSE(f.healthy(k * 0.05));
  // WHEN a trusted range reading arrives (0.7 m < 0.75 m) THEN vision is superseded
  const double t_range = k * 0.05;
  ASSERT_LT(d(t_range), 0.75);
  EXPECT_EQ(f.update_range(t_range, d(t_range), 0.0), Status::Ok);
  EXPECT_EQ(f.update_vision(t_range + 0.01, d(t_range + 0.01), 0.03), Status::OutOfRange);
  EXPECT_EQ(f.counters().vision_superseded, 1u);
  // and after the range goes stale vision is used again.
  EXPECT_TRUE(accepted(f.update_vision(t_range + 0.5, d(t_range + 0.5), 0.03)));
}

TEST(HeaveFilter, CheckVisionAnswersAsUpdateVisionWouldAndChangesNothing) {
  // GIVEN a filter running on range readings 0.6 m above the deck
  HeaveFilter<double> f;
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(accepted(f.update_range(k / 30.0, 0.6, 0.0)));
  const double t = 10 / 30.0;
  struct Case {
    double t, d, sd;
    Status want;
  };
  const Case cases[] = {
      {nan_d(), 0.6, 0.03, Status::TimeNonFinite},
      {t, nan_d(), 0.03, Status::NonFinite},
      {t, 0.6, inf_d(), Status::NonFinite},
      {t, -0.6, 0.03, Status::InvalidArgument},
      {t, 0.6, 0.0, Status::InvalidArgument},
      {t, 0.6, 5.0, Status::InvalidArgument},  // sd > vision_max_sd_m
      {t, 100.0, 0.03, Status::OutOfRange},    // > vision_max_distance_m
      {t, 0.6, 0.03, Status::OutOfRange},      // a fresh trusted range reading supersedes it
      {t + 1.0, 0.6, 0.03, Status::Ok},        // the range gone stale: it would be fused
  };
  for (const Case& c : cases) {
    // WHEN only checked THEN the answer is the one update_vision gives before fusing, nothing moved
    const HeaveFilter<double> before = f;
    EXPECT_EQ(f.check_vision(c.t, c.d, c.sd), c.want) << c.t << " " << c.d << " " << c.sd;
    EXPECT_EQ(f.time(), before.time());
    EXPECT_EQ(f.counters().vision_superseded, before.counters().vision_superseded);
    EXPECT_EQ(f.counters().invalid_inputs, before.counters().invalid_inputs);
    if (c.want != Status::Ok) {
      HeaveFilter<double> g = f;
      EXPECT_EQ(g.update_vision(c.t, c.d, c.sd), c.want);
      EXPECT_EQ(g.time(), f.time());
      EXPECT_EQ(g.state(), f.state());
    }
  }
}

TEST(HeaveFilter, AccelerationInputImprovesAManoeuvre) {
  // GIVEN a still deck and a vehicle oscillating vertically (0.15 m, 2.5 s period), 1 cm range noise
  const double w = 2.0 * kPiD / 2.5, A = 0.15;
  double rmse[2] = {0.0, 0.0};
  for (int with = 0; with < 2; ++with) {
    sim::Rng rng(3);
    HeaveFilter<double> f;
    double se = 0.0;
    int n = 0;
    for (int k = 0; k <= 120 * 40; ++k) {
      const double t = k / 120.0;
      if (with) (void)f.predict(t, -A * w * w * std::sin(w * t) + 0.05 * rng.normal());
      if (k % 4) continue;
      const double d = 1.0 - A * std::sin(w * t);  // vehicle z = -1 + A sin: d = z_deck - z_vehicle
      (void)f.update_range(t, d + 0.01 * rng.normal(), 0.0);
      if (t > 5.0) {
        const double e = f.v_rel_z_mps() - A * w * std::cos(w * t);
        se += e * e;
        ++n;
      }
    }
    rmse[with] = std::sqrt(se / n);
  }
  std::printf("  manoeuvre rmse_v: without accel %.4f, with accel %.4f m/s\n", rmse[0], rmse[1]);
  // THEN the reported acceleration helps substantially.
  EXPECT_LT(rmse[1], 0.7 * rmse[0]);
  EXPECT_LT(rmse[1], 0.03);
}

TEST(HeaveFilter, DeckVelocityByEq6) {
  EXPECT_DOUBLE_EQ(deck_velocity_z(0.3, 0.5), -0.2);
  HeaveFilter<double> f;
  for (int k = 0; k < 90; ++k) (void)f.update_range(k / 30.0, 0.5, 0.0);
  EXPECT_NEAR(f.deck_velocity_z(0.4), 0.4 - f.v_rel_z_mps(), 1e-15);
}

TEST(HeaveFilter, PredictAndUpdateAtTheSameStampAreBothAccepted) {
  HeaveFilter<double> f;
  ASSERT_EQ(f.update_range(0.0, 0.5, 0.0), Status::Ok);
  EXPECT_EQ(f.predict(0.1, 0.0), Status::Ok);
  EXPECT_EQ(f.update_range(0.1, 0.5, 0.0), Status::Ok);  // same stamp as the predict: fine
  EXPECT_EQ(f.update_range(0.1, 0.5, 0.0), Status::TimeRepeated);
  EXPECT_EQ(f.predict(0.1, 0.0), Status::TimeRepeated);
}

}  // namespace
}  // namespace deckland
