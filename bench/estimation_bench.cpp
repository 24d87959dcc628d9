// bench/estimation_bench.cpp — heave filter predict+update, deck predictor push and predict,
// one landing-machine step.
//
// Input stream: a deck heaving 0.2 m at a 5 s period under a still vehicle,
// the ultrasonic at 30 Hz reading ~1 m with 1 cm noise (precomputed: 7 whole
// periods, cycled, so the signal is continuous), vehicle acceleration 0.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstddef>

#include "flop_model.hpp"
#include "deckland/estimation/deck_accel_predictor.hpp"
#include "deckland/estimation/deck_predictor.hpp"
#include "deckland/estimation/heave_filter.hpp"
#include "deckland/fsm/landing_fsm.hpp"
#include "deckland/sim/random.hpp"

namespace {

namespace bench = deckland::bench;

constexpr double kRangeDt = 1.0 / 30.0;
constexpr std::size_t kRangeSamples = 7 * 150;  // 7 periods of 5 s at 30 Hz

struct RangeStream {
  std::array<double, kRangeSamples> range_m{};
  std::array<double, kRangeSamples> deck_z_m{};
  RangeStream() {
    deckland::sim::Rng rng(21);
    for (std::size_t i = 0; i < kRangeSamples; ++i) {
      const double t = static_cast<double>(i) * kRangeDt;
      const double heave = 0.2 * std::sin(2.0 * 3.141592653589793 * t / 5.0);
      const double noise = 0.01 * rng.normal();
      range_m[i] = 1.0 - heave + noise;  // deck up (NED z smaller) = shorter range
      deck_z_m[i] = -heave + noise;
    }
  }
};
const RangeStream& stream() {
  static const RangeStream s;
  return s;
}

void BM_HeaveFilter_PredictUpdate(benchmark::State& state) {
  deckland::HeaveFilterParams<double> params;
  const bool second_order = state.range(0) != 0;
  if (second_order) params.deck_accel_model = deckland::DeckAccelModel::SecondOrder;
  deckland::HeaveFilter<double> kf(params);
  const RangeStream& s = stream();
  double t = 0.0;
  std::size_t k = 0;
  for (int i = 0; i < 300; ++i) {  // 10 s warm-up
    t += kRangeDt;
    static_cast<void>(kf.predict(t, 0.0));
    static_cast<void>(kf.update_range(t, s.range_m[k], 0.02));
    k = (k + 1) % kRangeSamples;
  }
  int accepted = 0, calls = 0;
  for (auto _ : state) {
    t += kRangeDt;
    const deckland::Status a = kf.predict(t, 0.0);
    const deckland::Status b = kf.update_range(t, s.range_m[k], 0.02);
    benchmark::DoNotOptimize(a);
    benchmark::DoNotOptimize(b);
    accepted += b == deckland::Status::Ok ? 1 : 0;
    ++calls;
    k = (k + 1) % kRangeSamples;
  }
  state.counters["accepted"] = static_cast<double>(accepted) / calls;
  state.counters["flops"] =
      (second_order ? bench::kFlopsHeavePredictSecondOrder : bench::kFlopsHeavePredict) + bench::kFlopsHeaveUpdate;
}
// 0: the Singer model (the default); 1: DeckAccelModel::SecondOrder (an 8x8 matrix exponential per step)
BENCHMARK(BM_HeaveFilter_PredictUpdate)->Arg(0)->Arg(1);

// The deck predictors' 30-s warm-up (fitted and healthy): 900 pushes of the stream's deck z at
// 30 Hz. Returns the last stamp; the next push reads the stream at warmup_pushes() % kRangeSamples.
constexpr std::size_t warmup_pushes() { return 900; }
template <class Predictor>
double warm_up(Predictor& dp) {
  const RangeStream& s = stream();
  double t = 0.0;
  for (std::size_t i = 0; i < warmup_pushes(); ++i) {
    t += kRangeDt;
    static_cast<void>(dp.push(t, s.deck_z_m[i % kRangeSamples]));
  }
  return t;
}

// A deck predictor's push at 30 Hz after the warm-up; returns the grid samples per push for a grid
// of grid_period_s.
template <class Predictor>
double time_pushes(benchmark::State& state, Predictor& dp, double grid_period_s) {
  const RangeStream& s = stream();
  double t = warm_up(dp);
  std::size_t k = warmup_pushes() % kRangeSamples;
  const double t_first = t;
  for (auto _ : state) {
    t += kRangeDt;
    benchmark::DoNotOptimize(dp.push(t, s.deck_z_m[k]));
    k = (k + 1) % kRangeSamples;
  }
  const double per_push = (t - t_first) / grid_period_s / static_cast<double>(state.iterations());
  state.counters["grid_per_push"] = per_push;
  state.counters["healthy"] = dp.healthy() ? 1.0 : 0.0;
  return per_push;
}

void BM_DeckPredictor_Push(benchmark::State& state) {
  deckland::DeckPredictor<double> dp;
  // grid samples per push: 10 Hz grid / 30 Hz input
  const double per_push = time_pushes(state, dp, 0.1);
  state.counters["flops"] = per_push * bench::kFlopsDeckGridSample;
}
BENCHMARK(BM_DeckPredictor_Push);

void BM_DeckPredictor_Predict1500ms(benchmark::State& state) {
  deckland::DeckPredictor<double> dp;
  const double t = warm_up(dp);
  double z = 0.0, vz = 0.0;
  double ahead = 1.5;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ahead);
    benchmark::DoNotOptimize(dp.predict(t + ahead, z, vz));
    benchmark::DoNotOptimize(z);
    benchmark::DoNotOptimize(vz);
  }
  // newest grid sample is up to 0.1 s old: 15 or 16 AR steps
  state.counters["flops"] = bench::deck_predict_flops(15);
}
BENCHMARK(BM_DeckPredictor_Predict1500ms);

// DeckAccelPredictor<double, 36, 12>::push at 30 Hz: one 15 Hz grid sample every 2 pushes, each a
// rank-one update of the 35x35 normal matrix and 12 right-hand sides, and one 35x35 LDLT solve.
void BM_DeckAccelPredictor_Push(benchmark::State& state) {
  deckland::DeckAccelPredictor<double> dp;
  static_cast<void>(time_pushes(state, dp, dp.horizon_s() / (3 + 12)));  // the 15 Hz grid
}
BENCHMARK(BM_DeckAccelPredictor_Push);

void BM_DeckAccelPredictor_Predict(benchmark::State& state) {
  deckland::DeckAccelPredictor<double> dp;
  const double t = warm_up(dp);
  double a = 0.0, ahead = 0.3;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ahead);
    benchmark::DoNotOptimize(dp.predict(t + ahead, a));
    benchmark::DoNotOptimize(a);
  }
  state.counters["healthy"] = dp.healthy() ? 1.0 : 0.0;
}
BENCHMARK(BM_DeckAccelPredictor_Predict);

// One step of the landing machine in Tracking where no guard holds (every row
// leaving Tracking is evaluated, the machine stays): the longest step.
void BM_Fsm_StepTrackingNoTransition(benchmark::State& state) {
  deckland::FsmParams p;
  deckland::LandingSnapshot s;
  s.state = deckland::LandingState::Tracking;
  s.time_in_state_s = 5.0;
  s.vision_age_s = 0.03;
  s.pad_seen_since_entry = true;
  s.frames_seen = 50;
  s.frames_missed = 0;
  s.tags_seen = 8;
  s.horizontal_error_m = 0.5;
  s.frames_centred = 0;
  s.placed = true;
  s.height_m = 4.0;
  s.heave_healthy = false;
  s.rel_vz_mps = 0.1;
  deckland::fsm::Machine<deckland::LandingState> m(deckland::LandingState::Tracking);
  int transitions = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(s);
    const auto* row = m.step(deckland::kLandingTable,
                             [&](deckland::LandingGuard g) { return deckland::guard_holds(g, s, p); });
    benchmark::DoNotOptimize(row);
    transitions += row != nullptr ? 1 : 0;
    m.reset(deckland::LandingState::Tracking);
  }
  state.counters["transitions"] = transitions;
  state.counters["flops"] = 0.0;  // comparisons only
}
BENCHMARK(BM_Fsm_StepTrackingNoTransition);

}  // namespace
