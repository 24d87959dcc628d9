// Tests of estimation/deck_accel_predictor.hpp: the acceleration fit (Eq.: second derivative of a
// least-squares quadratic), accuracy on a sinusoid and on the simulated catamaran, and the
// contracts (health, horizon, gaps, reset, bad inputs, invalid params, no allocation). Built in one
// unity TU with the other estimation tests: every helper here is prefixed dap_.
#include "deckland/estimation/deck_accel_predictor.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include "alloc_counter.hpp"
#include "deckland/sim/random.hpp"
#include "deckland/sim/vessel.hpp"

namespace deckland {
namespace {

constexpr double dap_kRateHz = 30.0;

TEST(DeckAccelPredictor, TheQuadraticFitReturnsTheSecondDerivativeOfAParabolaExactly) {
  // GIVEN samples of z = 1 + 0.5 t - 1.7 t^2 (second derivative -3.4) spaced 0.1 s
  for (int m = 1; m <= 4; ++m) {
    std::array<double, 9> z{};
    for (int i = 0; i < 2 * m + 1; ++i) {
      const double t = (i - m) * 0.1 + 3.0;
      z[static_cast<std::size_t>(i)] = 1.0 + 0.5 * t - 1.7 * t * t;
    }
    // WHEN the acceleration is fitted over 2m + 1 of them
    const double a = acceleration_from_samples(z, m, 0.1);
    // THEN it is the parabola's
    EXPECT_NEAR(a, -3.4, 1e-9) << "m = " << m;
  }
}

TEST(DeckAccelPredictor, ASinusoidsAccelerationIsPredictedNowAndHalfASecondAhead) {
  // GIVEN a deck heaving 0.3 m at a 4-s period (acceleration amplitude 0.74 m/s^2), 30 Hz, 5 mm noise
  sim::Rng noise(7);
  const double w = 2.0 * kPi<double> / 4.0, amp = 0.3;
  DeckAccelPredictor<double> pred;
  double se0 = 0, se5 = 0, ss = 0;
  int n = 0;
  for (int k = 0; k < 30 * 60; ++k) {
    const double t = k / dap_kRateHz;
    ASSERT_EQ(pred.push(t, -0.5 + amp * std::sin(w * t) + noise.normal(0.0, 0.005)), Status::Ok);
    if (t < 20.0 || k % 3 != 0) continue;
    // WHEN its acceleration is predicted at the newest input and 0.5 s later, after 20 s
    double a0 = 0, a5 = 0;
    ASSERT_EQ(pred.predict(t, a0), Status::Ok);
    ASSERT_EQ(pred.predict(t + 0.5, a5), Status::Ok);
    const double true0 = -amp * w * w * std::sin(w * t), true5 = -amp * w * w * std::sin(w * (t + 0.5));
    se0 += (a0 - true0) * (a0 - true0);
    se5 += (a5 - true5) * (a5 - true5);
    ss += true0 * true0;
    ++n;
  }
  const double rms0 = std::sqrt(se0 / n), rms5 = std::sqrt(se5 / n), sd = std::sqrt(ss / n);
  std::printf("  sinusoid: acceleration sd %.3f m/s^2, rms error now %.3f, 0.5 s ahead %.3f\n", sd, rms0, rms5);
  // THEN both are within a tenth of the acceleration's sd (the quadratic's smoothing attenuates a
  // 4-s sinusoid's acceleration by 1.6 %)
  EXPECT_LT(rms0, 0.1 * sd);
  EXPECT_LT(rms5, 0.1 * sd);
}

TEST(DeckAccelPredictor, TheSimulatedSeaState3DeckIsPredictedBetterThanByItsMeanAcceleration) {
  // GIVEN the simulated catamaran in sea state 3, the pad centre's NED z at 30 Hz with 1 cm noise
  const sim::Rng master(3);
  const sim::VesselMotion vessel(sim::VesselParams{}, master.split(0));
  ASSERT_TRUE(vessel.ok());
  sim::Rng noise = master.split(1);
  DeckAccelPredictor<double> pred;
  double se = 0, ss = 0;
  int n = 0;
  for (int k = 0; k < 30 * 120; ++k) {
    const double t = k / dap_kRateHz;
    static_cast<void>(pred.push(t, vessel.state(t).world_T_platform.translation().z() + noise.normal(0.0, 0.01)));
    if (t < 30.0 || k % 3 != 0) continue;
    // WHEN the acceleration 0.25 s ahead is predicted, from 30 s on
    double a = 0;
    ASSERT_EQ(pred.predict(t + 0.25, a), Status::Ok);
    const double h = 0.005;  // the true acceleration by a central difference of the true velocity
    const double a_true = (vessel.state(t + 0.25 + h).v_pad_world_mps.z() - vessel.state(t + 0.25 - h).v_pad_world_mps.z()) / (2 * h);
    se += (a - a_true) * (a - a_true);
    ss += a_true * a_true;
    ++n;
  }
  const double rms = std::sqrt(se / n), sd = std::sqrt(ss / n);
  std::printf("  sea state 3 pad: acceleration sd %.3f m/s^2, rms error 0.25 s ahead %.3f (%.2f of the sd)\n", sd,
              rms, rms / sd);
  // THEN the error is well under the acceleration's own sd (measured here 0.6 of it: the hull's
  // high-frequency heave is not predictable from 1-cm samples)
  EXPECT_LT(rms, 0.75 * sd);
}

TEST(DeckAccelPredictor, ItIsHealthyOnlyAfterWarmUpAndAFullHistoryAndAnswersUpToItsHorizon) {
  // GIVEN a fresh predictor with the default warm-up (5 s of training rows) and one without any
  DeckAccelPredictor<double> pred;
  DeckAccelPredictorParams<double> p0;
  p0.warmup_s = 0.0;
  DeckAccelPredictor<double> eager(p0);
  double a = 1.0;
  EXPECT_EQ(pred.predict(0.0, a), Status::NotInitialized);
  EXPECT_EQ(a, 0.0);
  EXPECT_TRUE(std::isnan(pred.newest_sample_s()));
  EXPECT_TRUE(std::isnan(pred.smoothed_past_accel_mps2()));
  // WHEN both are fed a 5-s sinusoid at 30 Hz for 6 s (90 grid samples: training rows start at the
  // 54th, 2m + Heads + History, so ~2.5 s of rows)
  auto z = [](double t) { return 0.2 * std::sin(2.0 * kPi<double> * t / 5.0); };
  int k = 0;
  for (; k < 180; ++k) {
    ASSERT_EQ(pred.push(k / dap_kRateHz, z(k / dap_kRateHz)), Status::Ok);
    ASSERT_EQ(eager.push(k / dap_kRateHz, z(k / dap_kRateHz)), Status::Ok);
  }
  // THEN only the one without a warm-up is healthy
  EXPECT_TRUE(eager.healthy());
  EXPECT_FALSE(pred.healthy());
  EXPECT_EQ(pred.predict(6.0, a), Status::NotInitialized);
  // WHEN fed for 4 s more (~6.5 s of rows)
  for (; k < 300; ++k) ASSERT_EQ(pred.push(k / dap_kRateHz, z(k / dap_kRateHz)), Status::Ok);
  // THEN it is healthy too, and it answers up to horizon_s() past its newest sample, OutOfRange beyond
  ASSERT_TRUE(pred.healthy());
  const double t0 = pred.newest_sample_s();
  EXPECT_NEAR(pred.horizon_s(), (3 + 12) / 15.0, 1e-12);
  double a_now = 0.0, a_past = 1.0;
  EXPECT_EQ(pred.predict(t0, a_now), Status::Ok);
  EXPECT_EQ(pred.predict(t0 - 5.0, a_past), Status::Ok);  // before the newest sample: the value at it
  EXPECT_EQ(a_past, a_now);
  EXPECT_EQ(pred.predict(t0 + pred.horizon_s() - 1e-6, a), Status::Ok);
  EXPECT_TRUE(std::isfinite(a));
  a = 1.0;
  EXPECT_EQ(pred.predict(t0 + pred.horizon_s() + 0.01, a), Status::OutOfRange);
  EXPECT_EQ(a, 0.0);
  EXPECT_TRUE(std::isfinite(pred.smoothed_past_accel_mps2()));
}

TEST(DeckAccelPredictor, AGapRestartsTheHistoryKeepsTheFitAndAResetForgetsBoth) {
  // GIVEN a healthy predictor
  DeckAccelPredictor<double> pred;
  auto z = [](double t) { return 0.2 * std::sin(2.0 * kPi<double> * t / 5.0); };
  for (int k = 0; k < 600; ++k) ASSERT_EQ(pred.push(k / dap_kRateHz, z(k / dap_kRateHz)), Status::Ok);
  ASSERT_TRUE(pred.healthy());
  const auto w = pred.weights();
  // WHEN the input stops for longer than max_gap_s (0.15 s: a sonar dropout is not bridged by a line)
  const double t1 = 599 / dap_kRateHz + 0.5;
  EXPECT_EQ(pred.push(t1, z(t1)), Status::TimeGap);
  // THEN the fit is kept, and it is unhealthy until History + m + 1 = 40 grid samples are in
  EXPECT_EQ(pred.weights(), w);
  EXPECT_FALSE(pred.healthy());
  const double g = DeckAccelPredictorParams<double>{}.sample_period_s;
  for (int j = 1; j <= 38; ++j) {  // inputs half a grid period after grid point j: one sample each
    const double t = t1 + (j + 0.5) * g;
    ASSERT_EQ(pred.push(t, z(t)), Status::Ok);
  }
  EXPECT_FALSE(pred.healthy()) << "39 samples";
  const double t40 = t1 + 39.5 * g;
  ASSERT_EQ(pred.push(t40, z(t40)), Status::Ok);
  EXPECT_TRUE(pred.healthy()) << "40 samples";
  // WHEN it is reset
  pred.reset();
  // THEN it is as new
  EXPECT_FALSE(pred.healthy());
  double a = 1.0;
  EXPECT_EQ(pred.predict(30.0, a), Status::NotInitialized);
  EXPECT_TRUE(pred.weights().isZero());
}

TEST(DeckAccelPredictor, BadInputsAnswerAStatusAndChangeNothing) {
  // GIVEN a predictor fed for a while
  DeckAccelPredictor<double> pred;
  for (int k = 0; k < 500; ++k) ASSERT_EQ(pred.push(k / dap_kRateHz, 0.1 * std::sin(k * 0.05)), Status::Ok);
  const auto w = pred.weights();
  const double t_new = pred.newest_sample_s();
  const double t_last = 499 / dap_kRateHz;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  // WHEN it is given bad inputs
  EXPECT_EQ(pred.push(nan, 0.0), Status::TimeNonFinite);
  EXPECT_EQ(pred.push(t_last + 0.1, nan), Status::NonFinite);
  EXPECT_EQ(pred.push(t_last + 0.1, inf), Status::NonFinite);
  EXPECT_EQ(pred.push(t_last + 0.1, 2e4), Status::OutOfRange);
  EXPECT_EQ(pred.push(t_last - 1.0, 0.0), Status::TimeOutOfOrder);
  EXPECT_EQ(pred.push(t_last, 0.0), Status::TimeRepeated);
  double a = 1.0;
  EXPECT_EQ(pred.predict(nan, a), Status::TimeNonFinite);
  EXPECT_EQ(a, 0.0);
  // THEN nothing changed
  EXPECT_EQ(pred.weights(), w);
  EXPECT_EQ(pred.newest_sample_s(), t_new);
  EXPECT_EQ(pred.push(t_last + 1.0 / dap_kRateHz, 0.0), Status::Ok);
}

TEST(DeckAccelPredictor, AnAccelerationBeyondItsBoundIsNeitherLearntNorPassedOn) {
  // GIVEN a deck heaving 10 m at a 4-s period: acceleration amplitude 24.7 m/s^2, beyond
  // max_abs_accel_mps2 (20) around every crest and trough
  DeckAccelPredictor<double> pred;
  auto z = [](double t) { return 10.0 * std::sin(2.0 * kPi<double> / 4.0 * t); };
  for (int k = 0; k < 30 * 40; ++k) {
    const double t = k / dap_kRateHz;
    ASSERT_EQ(pred.push(t, z(t)), Status::Ok);
  }
  // THEN the rows whose targets are all within the bound were learnt (it is healthy)
  ASSERT_TRUE(pred.healthy());
  // AND WHEN it predicts through a period
  int refused = 0, answered = 0;
  for (int i = 0; i < 15; ++i) {
    double a = 0;
    const Status s = pred.predict(pred.newest_sample_s() + i / 15.0, a);  // up to its 1-s horizon
    // THEN an answer is within the bound, or refused as OutOfRange with 0
    if (s == Status::OutOfRange) {
      ++refused;
      EXPECT_EQ(a, 0.0);
    } else {
      ASSERT_EQ(s, Status::Ok);
      ++answered;
      EXPECT_LE(std::abs(a), 20.0);
    }
  }
  EXPECT_GT(refused, 0);
  EXPECT_GT(answered, 0);
}

TEST(DeckAccelPredictor, InvalidParamsAreNamedAndNothingIsLearnt) {
  using P = DeckAccelPredictorParams<double>;
  auto bad = [](auto set) {
    P p;
    set(p);
    return p.validate();
  };
  EXPECT_EQ(P{}.validate(), nullptr);
  EXPECT_STREQ(bad([](P& p) { p.sample_period_s = 0.0; }), "sample_period_s");
  EXPECT_STREQ(bad([](P& p) { p.sample_period_s = std::numeric_limits<double>::quiet_NaN(); }), "sample_period_s");
  EXPECT_STREQ(bad([](P& p) { p.smoothing_half_samples = 0; }), "smoothing_half_samples");
  EXPECT_STREQ(bad([](P& p) { p.smoothing_half_samples = P::kMaxHalf + 1; }), "smoothing_half_samples");
  EXPECT_STREQ(bad([](P& p) { p.memory_s = 0.1; }), "memory_s");
  EXPECT_STREQ(bad([](P& p) { p.warmup_s = -1.0; }), "warmup_s");
  EXPECT_STREQ(bad([](P& p) { p.max_gap_s = 100.0; }), "max_gap_s");
  EXPECT_STREQ(bad([](P& p) { p.ridge = -1.0; }), "ridge");
  EXPECT_STREQ(bad([](P& p) { p.ridge = 0.0; }), "ridge");
  EXPECT_STREQ(bad([](P& p) { p.max_abs_accel_mps2 = 0.0; }), "max_abs_accel_mps2");
  P p;
  p.memory_s = -5.0;
  DeckAccelPredictor<double> pred(p);
  EXPECT_FALSE(pred.config_ok());
  EXPECT_EQ(pred.push(0.0, 0.0), Status::InvalidParams);
  double a = 1.0;
  EXPECT_EQ(pred.predict(0.0, a), Status::NotInitialized);
  EXPECT_EQ(a, 0.0);
}

TEST(DeckAccelPredictor, WorksInFloatAndAllocatesNothing) {
  // GIVEN a float predictor and a double one (on the stack)
  DeckAccelPredictor<float> pf;
  DeckAccelPredictor<double> pd;
  double sink = 0;
  {
    // WHEN both are fed, predict, meet a gap and a reset inside a no-allocation scope
    test::NoAllocScope guard;
    for (int k = 0; k < 30 * 15; ++k) {
      const double t = k / dap_kRateHz;
      const double z = 0.2 * std::sin(2.0 * kPi<double> * t / 5.0);
      static_cast<void>(pf.push(t, static_cast<float>(z)));
      static_cast<void>(pd.push(t, z));
      float af = 0;
      double ad = 0;
      static_cast<void>(pf.predict(t + 0.3, af));
      static_cast<void>(pd.predict(t + 0.3, ad));
      sink += static_cast<double>(af) + ad;
    }
    static_cast<void>(pd.push(30.0, 0.0));  // a gap
    pd.reset();
    // THEN nothing was allocated, and the float one predicts like the double one
    EXPECT_EQ(guard.allocations(), 0u);
  }
  EXPECT_TRUE(std::isfinite(sink));
  ASSERT_TRUE(pf.healthy());
  float af = 0;
  double ad = 0;
  DeckAccelPredictor<double> pd2;
  for (int k = 0; k < 30 * 15; ++k) {
    const double t = k / dap_kRateHz;
    static_cast<void>(pd2.push(t, 0.2 * std::sin(2.0 * kPi<double> * t / 5.0)));
  }
  ASSERT_EQ(pf.predict(15.0, af), Status::Ok);
  ASSERT_EQ(pd2.predict(15.0, ad), Status::Ok);
  EXPECT_NEAR(static_cast<double>(af), ad, 0.02);
}

}  // namespace
}  // namespace deckland
