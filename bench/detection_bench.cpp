// bench/detection_bench.cpp — AprilTag detection (+ fusion) of a rendered 640x480 frame
// (built only with DECKLAND_BENCH_HAVE_APRILTAG).
//
// The frames: sim::PadRenderer's pictures of the reference pad from the
// 13-tag view (Arg 13: camera 1.05 m above the pad centre) and the 8-tag view
// (Arg 8: 3 m) of bench_scenes.hpp, with a 0.6 px optical blur and 2 grey
// levels of sensor noise, rendered once. Each iteration runs libapriltag 3.3
// (tag36h11, one thread, refine_edges, adapters/apriltag.hpp) on the full
// frame at quad_decimate 1 or 2, or AdaptiveTagDetector (adaptive decimation
// and region of interest around a prior), and for the "DetectJoint" rows
// fuses the detections with Joint. libapriltag allocates per frame (not
// deckland's).
#ifdef DECKLAND_BENCH_HAVE_APRILTAG

#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "bench_scenes.hpp"
#include "deckland/adapters/adaptive_detector.hpp"
#include "deckland/adapters/apriltag.hpp"
#include "deckland/sim/pad_renderer.hpp"
#include "deckland/core/so3.hpp"
#include "deckland/vision/pose_fusion.hpp"

namespace {

namespace bench = deckland::bench;

std::vector<std::uint8_t> render(int n_tags) {
  deckland::sim::RenderParams rp;
  rp.blur_sigma_px = 0.6;
  rp.noise_sd_grey = 2.0;
  deckland::sim::PadRenderer renderer(bench::pad(), rp);
  std::vector<std::uint8_t> im(640 * 480, 0);
  deckland::sim::Rng rng(41);
  const deckland::Status s =
      renderer.render(bench::camera(), bench::scene(n_tags).camera_T_platform, rng, im.data(), 640, 480, 640);
  if (s != deckland::Status::Ok) im.clear();
  return im;
}

const std::vector<std::uint8_t>& frame(int n_tags) {
  static const std::vector<std::uint8_t> f13 = render(13);
  static const std::vector<std::uint8_t> f8 = render(8);
  return n_tags == 13 ? f13 : f8;
}

void detect_bench(benchmark::State& state, float decimate, bool fuse) {
  const auto& img = frame(static_cast<int>(state.range(0)));
  if (img.empty()) {
    state.SkipWithError("render failed");
    return;
  }
  deckland::adapters::AprilTagDetectorParams dp;
  dp.quad_decimate = decimate;
  deckland::adapters::AprilTagDetector det(dp);
  const deckland::PoseFusion<double> fusion(bench::pad(), bench::camera());
  deckland::StaticVector<deckland::TagObservation<double>, 32> out;
  int detected = 0, used = 0;
  for (auto _ : state) {
    const deckland::Status s = det.detect(img.data(), 640, 480, 640, out);
    benchmark::DoNotOptimize(s);
    detected = static_cast<int>(out.size());
    if (fuse) {
      auto r = fusion.fuse(deckland::Span<deckland::TagObservation<double>>(out.data(), out.size()),
                           deckland::FusionMethod::Joint);
      benchmark::DoNotOptimize(r);
      used = r.n_used;
    }
  }
  state.counters["tags_detected"] = detected;
  if (fuse) state.counters["tags_used"] = used;
}
void BM_Detect_FullFrame_Decimate1(benchmark::State& state) { detect_bench(state, 1.0f, false); }
void BM_Detect_FullFrame_Decimate2(benchmark::State& state) { detect_bench(state, 2.0f, false); }
void BM_DetectJoint_FullFrame_Decimate1(benchmark::State& state) { detect_bench(state, 1.0f, true); }
void BM_DetectJoint_FullFrame_Decimate2(benchmark::State& state) { detect_bench(state, 2.0f, true); }
BENCHMARK(BM_Detect_FullFrame_Decimate1)->Arg(13)->Arg(8)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Detect_FullFrame_Decimate2)->Arg(13)->Arg(8)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectJoint_FullFrame_Decimate1)->Arg(13)->Arg(8)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectJoint_FullFrame_Decimate2)->Arg(13)->Arg(8)->Unit(benchmark::kMillisecond);

// adapters/adaptive_detector.hpp with its defaults, given as prior the true
// pose moved by 3 cm and 0.02 rad (a frame-old fused pose), + Joint.
void BM_DetectJoint_Adaptive(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto& img = frame(n);
  if (img.empty()) {
    state.SkipWithError("render failed");
    return;
  }
  deckland::adapters::AdaptiveTagDetector<double> det(bench::pad(), bench::camera());
  const deckland::PoseFusion<double> fusion(bench::pad(), bench::camera());
  const deckland::Transform3<double> prior = bench::frame_old_prior(bench::scene(n));
  deckland::StaticVector<deckland::TagObservation<double>, 32> out;
  deckland::adapters::AdaptiveDetectionInfo info;
  int used = 0;
  for (auto _ : state) {
    const deckland::Status s = det.detect(img.data(), 640, 480, 640, &prior, out, &info);
    benchmark::DoNotOptimize(s);
    auto r = fusion.fuse(deckland::Span<deckland::TagObservation<double>>(out.data(), out.size()),
                         deckland::FusionMethod::Joint, &prior);
    benchmark::DoNotOptimize(r);
    used = r.n_used;
  }
  state.counters["tags_detected"] = static_cast<double>(out.size());
  state.counters["tags_used"] = used;
  state.counters["decimate"] = info.final_decimate;
  state.counters["detected_fraction"] = info.detected_fraction;
  state.counters["passes"] = info.passes;
}
BENCHMARK(BM_DetectJoint_Adaptive)->Arg(13)->Arg(8)->Unit(benchmark::kMillisecond);

}  // namespace

#endif  // DECKLAND_BENCH_HAVE_APRILTAG
