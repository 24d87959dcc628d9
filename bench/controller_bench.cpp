// bench/controller_bench.cpp — LandingController::step and push_tags with 13 tags fused by Joint.
//
// A steady input stream, not the closed loop (that is sim_bench.cpp's
// Sim_ControlTick): the vehicle hovers with its camera
// 1.05 m above the centre of a still pad (the 13-tag view of
// bench_scenes.hpp), gear 0.95 m above the pad. Every 50 Hz tick: its
// vehicle state; the ultrasonic on 3 ticks of 5 (30 Hz) reading 1.05 m with
// 5 mm noise; a camera frame on 2 ticks of 5 (20 Hz, exposed 50 ms before
// arrival) with 13 tags fused by Joint (the default method) with its direct
// path turned on (FusionParams' default; LandingParams turns it off) from the
// previous frame's pose, which push_tags passes as the prior; then step().
// Params: placement distance 0.05 m (so that the vehicle above the pad
// counts as placed) and a compensation time-out of 1e6 s, so the machine
// goes Rendezvous -> Initialization -> Tracking -> Compensation and stays
// there (final descent, waiting for contact). 60 s of ticks are run before
// timing. The timed call is measured with steady_clock around it alone
// (manual time = the mean; counter call_median_ns = the median of the
// individual calls, which bench/README.md reports; both include one clock
// read, about half of BM_Clock_SteadyClockPair). A 50 Hz tick's whole
// median is mostly a tick without a frame (3 ticks of 5).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>
#include <vector>

#include "bench_scenes.hpp"
#include "flop_model.hpp"
#include "deckland/landing_controller.hpp"
#include "deckland/sim/random.hpp"

namespace {

namespace bench = deckland::bench;
using Clock = std::chrono::steady_clock;

enum class Timed { Step, PushTags, WholeTick };

class ControllerRig {
 public:
  ControllerRig() : ctl_(bench::pad(), params()) {
    const bench::Scene& sc = bench::scene(13);
    // body origin 0.05 m above the camera (LandingParams::body_T_camera)
    const deckland::Mat3<double> world_R_body = sc.world_T_camera.linear() * deckland::body_R_camera_down<double>().transpose();
    vehicle_.p_world_m = sc.world_T_camera.translation() - world_R_body * deckland::Vec3<double>(0, 0, 0.05);
    vehicle_.world_q_body = deckland::Quat<double>(world_R_body);
    vehicle_.a_world_mps2.setZero();
    deckland::sim::Rng rng(31);
    for (double& r : range_noise_) r = 0.005 * rng.normal();
    for (int i = 0; i < 3000; ++i) static_cast<void>(tick(Timed::WholeTick));  // 60 s
  }

  static deckland::LandingParams<double> params() {
    deckland::LandingParams<double> p;
    p.fusion.method = deckland::FusionMethod::Joint;
    p.fusion.joint_direct_seed = true;  // off in LandingParams' defaults (see there); timed here as the fusion's default
    p.placement.distance_m = 0.05;
    p.fsm.compensation_timeout_s = 1e6;
    return p;
  }

  /// One 50 Hz tick; returns the seconds spent in the timed call (the whole tick for WholeTick).
  double tick(Timed timed) {
    ++n_;
    t_ = 0.02 * static_cast<double>(n_);
    const int phase = static_cast<int>(n_ % 5);
    double dt = 0.0;
    const Clock::time_point t_tick = Clock::now();
    deckland::VehicleState<double> s = vehicle_;
    s.t = t_;
    static_cast<void>(ctl_.push_vehicle_state(s));
    if (phase == 0 || phase == 2 || phase == 3) {
      static_cast<void>(ctl_.push_range(t_, 1.05 + range_noise_[n_ % range_noise_.size()]));
    }
    if (phase == 0 || phase == 2) {
      const auto& f = bench::scene(13).frames[frame_];
      frame_ = (frame_ + 1) % bench::kFrames;
      const deckland::Span<deckland::TagObservation<double>> tags(f.data(), f.size());
      const Clock::time_point a = Clock::now();
      const deckland::Status st = ctl_.push_tags(t_ - 0.05, tags);
      const Clock::time_point b = Clock::now();
      benchmark::DoNotOptimize(st);
      if (timed == Timed::PushTags) dt = std::chrono::duration<double>(b - a).count();
      frames_ok_ += st == deckland::Status::Ok ? 1 : 0;
      ++frames_;
    }
    const Clock::time_point a = Clock::now();
    const auto sp = ctl_.step(t_);
    const Clock::time_point b = Clock::now();
    benchmark::DoNotOptimize(sp);
    if (timed == Timed::Step) dt = std::chrono::duration<double>(b - a).count();
    if (timed == Timed::WholeTick) dt = std::chrono::duration<double>(b - t_tick).count();
    compensation_ += sp.state == deckland::LandingState::Compensation ? 1 : 0;
    ++steps_;
    return dt;
  }
  bool is_frame_tick_next() const { return (n_ + 1) % 5 == 0 || (n_ + 1) % 5 == 2; }

  void reset_counts() { frames_ = frames_ok_ = steps_ = compensation_ = 0; }
  double frames_ok_fraction() const { return frames_ > 0 ? static_cast<double>(frames_ok_) / frames_ : 0.0; }
  double compensation_fraction() const { return steps_ > 0 ? static_cast<double>(compensation_) / steps_ : 0.0; }
  int tags_used() const { return ctl_.last_fusion().n_used; }
  const deckland::LandingController<double>& controller() const { return ctl_; }

 private:
  deckland::LandingController<double> ctl_;
  deckland::VehicleState<double> vehicle_;
  std::array<double, 97> range_noise_{};
  long n_ = 0;
  double t_ = 0.0;
  std::size_t frame_ = 0;
  long frames_ = 0, frames_ok_ = 0, steps_ = 0, compensation_ = 0;
};

// The median of the individual call times: unlike their mean (the manual
// time), it is not inflated by the rare preemptions of a shared machine.
double median_ns(std::vector<double>& v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return 1e9 * v[v.size() / 2];
}

void set_counters(benchmark::State& state, const ControllerRig& rig) {
  state.counters["in_compensation"] = rig.compensation_fraction();
  state.counters["frames_ok"] = rig.frames_ok_fraction();
  state.counters["tags_used"] = rig.tags_used();
}

// One step() of the 50 Hz stream (2 of 5 steps follow a frame).
void BM_Controller_Step13Joint(benchmark::State& state) {
  ControllerRig rig;
  rig.reset_counts();
  std::vector<double> calls;
  calls.reserve(1 << 22);
  for (auto _ : state) {
    const double dt = rig.tick(Timed::Step);
    state.SetIterationTime(dt);
    if (calls.size() < calls.capacity()) calls.push_back(dt);
  }
  set_counters(state, rig);
  state.counters["call_median_ns"] = median_ns(calls);
  // approximate hand count (bench/README.md): heave prediction on an estimate copy (kFlopsHeavePredict
  // without the retractable state's propagation, which the copy drops, + 5 for the copy's checks),
  // attitude and sensor offsets (45), pad and placement geometry (100), yaw limits (45), PI and
  // compensation (40)
  state.counters["flops"] = bench::kFlopsHeavePredict - bench::kFlopsHeaveRetractable + 5 + 45 + 100 + 45 + 40;
}
BENCHMARK(BM_Controller_Step13Joint)->UseManualTime();

// push_tags of one 13-tag frame (fusion by Joint, pad in the world, trackers, heave and deck
// predictor updates), timed alone; the other inputs of the stream run untimed around it.
void BM_Controller_PushTags13Joint(benchmark::State& state) {
  ControllerRig rig;
  rig.reset_counts();
  double flops_fusion = 0.0;
  {
    // with the prior the controller passes: the previous frame's pose (Joint's direct path)
    const deckland::PoseFusion<double> fusion(bench::pad(), bench::camera());
    const deckland::Transform3<double> prior = rig.controller().last_fusion().camera_T_platform;
    for (const auto& f : bench::scene(13).frames) {
      flops_fusion += bench::fusion_flops(fusion, f, deckland::FusionMethod::Joint, &prior);
    }
    flops_fusion /= static_cast<double>(bench::kFrames);
  }
  std::vector<double> calls;
  calls.reserve(1 << 20);
  for (auto _ : state) {
    while (!rig.is_frame_tick_next()) static_cast<void>(rig.tick(Timed::PushTags));
    const double dt = rig.tick(Timed::PushTags);
    state.SetIterationTime(dt);
    if (calls.size() < calls.capacity()) calls.push_back(dt);
  }
  set_counters(state, rig);
  state.counters["call_median_ns"] = median_ns(calls);
  // Joint fusion + pad_in_world (~250) + pad tracker update (~400) + heave predict and vision
  // update (kFlopsHeavePredict + kFlopsHeaveUpdate) + half a deck-predictor grid sample (20 Hz on 10 Hz)
  state.counters["flops"] = flops_fusion + 250 + 400 + bench::kFlopsHeavePredict + bench::kFlopsHeaveUpdate +
                            0.5 * bench::kFlopsDeckGridSample;
}
BENCHMARK(BM_Controller_PushTags13Joint)->UseManualTime();

// A whole 50 Hz tick: vehicle state, range (3/5), frame (2/5), step.
void BM_Controller_WholeTick13Joint(benchmark::State& state) {
  ControllerRig rig;
  rig.reset_counts();
  std::vector<double> calls;
  calls.reserve(1 << 22);
  for (auto _ : state) {
    const double dt = rig.tick(Timed::WholeTick);
    state.SetIterationTime(dt);
    if (calls.size() < calls.capacity()) calls.push_back(dt);
  }
  set_counters(state, rig);
  state.counters["call_median_ns"] = median_ns(calls);
}
BENCHMARK(BM_Controller_WholeTick13Joint)->UseManualTime();

}  // namespace
