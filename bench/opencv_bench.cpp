// bench/opencv_bench.cpp — the OpenCV peer on the same corners (built only with
// DECKLAND_BENCH_HAVE_OPENCV, when OpenCV's core and calib3d are found).
//
// What a ROS user would otherwise call on deckland's input:
//  - cv::solvePnP(SOLVEPNP_SQPNP) on every corner of every tag (52 for 13
//    tags; model points in the platform frame) followed by
//    cv::solvePnPRefineLM, as a careful user would;
//  - cv::solvePnPRefineLM alone from a frame-old prior (a tracking user's call);
//  - cv::solvePnP(SOLVEPNP_IPPE_SQUARE) per tag (its corner order is
//    deckland's: (-s/2, s/2), (s/2, s/2), (s/2, -s/2), (-s/2, -s/2)).
// Same camera (K from PinholeCamera, no distortion; OpenCV's pixel centres
// are deckland's), same noisy frames as fusion_bench.cpp. One OpenCV thread.
#ifdef DECKLAND_BENCH_HAVE_OPENCV

#include <benchmark/benchmark.h>

#include <array>
#include <cstddef>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "bench_scenes.hpp"

namespace {

namespace bench = deckland::bench;

struct CvFrame {
  std::vector<cv::Point3d> object;  // platform frame, m
  std::vector<cv::Point2d> image;   // px
};

cv::Mat camera_matrix() {
  const auto& c = bench::camera();
  return (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
}

CvFrame to_cv(const bench::Observations& obs) {
  CvFrame f;
  for (const auto& o : obs) {
    const auto* spec = bench::pad().find(o.id);
    for (int c = 0; c < 4; ++c) {
      const deckland::Vec3<double> X = spec->platform_T_tag * deckland::tag_corner<double>(c, spec->size_m);
      f.object.emplace_back(X.x(), X.y(), X.z());
      const auto& u = o.corners_px[static_cast<std::size_t>(c)];
      f.image.emplace_back(u.x(), u.y());
    }
  }
  return f;
}

const std::array<CvFrame, bench::kFrames>& cv_frames(int n) {
  static std::array<std::array<CvFrame, bench::kFrames>, 4> all = [] {
    cv::setNumThreads(1);
    std::array<std::array<CvFrame, bench::kFrames>, 4> a;
    const int ns[4] = {1, 4, 8, 13};
    for (int i = 0; i < 4; ++i) {
      for (std::size_t k = 0; k < bench::kFrames; ++k) a[static_cast<std::size_t>(i)][k] = to_cv(bench::scene(ns[i]).frames[k]);
    }
    return a;
  }();
  return all[n == 1 ? 0 : n == 4 ? 1 : n == 8 ? 2 : 3];
}

void sqpnp_bench(benchmark::State& state, bool refine) {
  const int n = static_cast<int>(state.range(0));
  const auto& frames = cv_frames(n);
  const cv::Mat K = camera_matrix();
  const cv::Mat dist;
  std::size_t k = 0;
  cv::Mat rvec, tvec;
  for (auto _ : state) {
    const CvFrame& f = frames[k];
    const bool ok = cv::solvePnP(f.object, f.image, K, dist, rvec, tvec, false, cv::SOLVEPNP_SQPNP);
    if (refine) cv::solvePnPRefineLM(f.object, f.image, K, dist, rvec, tvec);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(tvec.data);
    k = (k + 1) % bench::kFrames;
  }
  state.counters["corners"] = static_cast<double>(frames[0].object.size());
}
void BM_OpenCV_SqpnpLM(benchmark::State& state) { sqpnp_bench(state, true); }
void BM_OpenCV_Sqpnp(benchmark::State& state) { sqpnp_bench(state, false); }
BENCHMARK(BM_OpenCV_SqpnpLM)->Arg(1)->Arg(4)->Arg(8)->Arg(13);

// cv::solvePnPRefineLM alone from the frame-old prior of Fusion_JointPrior (a
// tracking user's warm start: no SQPnP), for the warm-to-warm comparison.
void BM_OpenCV_RefineLMFromPrior(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto& frames = cv_frames(n);
  const cv::Mat K = camera_matrix();
  const cv::Mat dist;
  const deckland::Transform3<double> prior = bench::frame_old_prior(bench::scene(n));
  cv::Mat R0(3, 3, CV_64F), r0, t0(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R0.at<double>(i, j) = prior.linear()(i, j);
    t0.at<double>(i) = prior.translation()(i);
  }
  cv::Rodrigues(R0, r0);
  cv::Mat rvec = r0.clone(), tvec = t0.clone();
  std::size_t k = 0;
  for (auto _ : state) {
    r0.copyTo(rvec);
    t0.copyTo(tvec);
    const CvFrame& f = frames[k];
    cv::solvePnPRefineLM(f.object, f.image, K, dist, rvec, tvec);
    benchmark::DoNotOptimize(tvec.data);
    k = (k + 1) % bench::kFrames;
  }
  state.counters["corners"] = static_cast<double>(frames[0].object.size());
}
BENCHMARK(BM_OpenCV_RefineLMFromPrior)->Arg(13);
BENCHMARK(BM_OpenCV_Sqpnp)->Arg(13);

// SOLVEPNP_IPPE_SQUARE on every tag of the 13-tag frame (13 calls per
// iteration), or (Arg 1) on the one tag planar_bench uses: tag 10 of the
// 8-tag view, a 0.30 m tag about 53 px across.
void BM_OpenCV_IppeSquarePerTag(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bench::Scene& sc = bench::scene(n == 1 ? 8 : 13);
  const cv::Mat K = camera_matrix();
  const cv::Mat dist;
  // per frame, per tag: 4 model points in the tag frame and 4 pixels
  std::array<std::vector<std::pair<std::vector<cv::Point3d>, std::vector<cv::Point2d>>>, bench::kFrames> tags;
  for (std::size_t k = 0; k < bench::kFrames; ++k) {
    for (const auto& o : sc.frames[k]) {
      if (n == 1 && o.id != bench::kPlanarTagId) continue;
      const double s = bench::pad().find(o.id)->size_m;
      std::vector<cv::Point3d> X = {{-s / 2, s / 2, 0}, {s / 2, s / 2, 0}, {s / 2, -s / 2, 0}, {-s / 2, -s / 2, 0}};
      std::vector<cv::Point2d> u;
      for (const auto& c : o.corners_px) u.emplace_back(c.x(), c.y());
      tags[k].emplace_back(X, u);
      if (n == 1) break;
    }
  }
  std::size_t k = 0;
  cv::Mat rvec, tvec;
  for (auto _ : state) {
    for (const auto& t : tags[k]) {
      const bool ok = cv::solvePnP(t.first, t.second, K, dist, rvec, tvec, false, cv::SOLVEPNP_IPPE_SQUARE);
      benchmark::DoNotOptimize(ok);
      benchmark::DoNotOptimize(tvec.data);
    }
    k = (k + 1) % bench::kFrames;
  }
}
BENCHMARK(BM_OpenCV_IppeSquarePerTag)->Arg(1)->Arg(13);

}  // namespace

#endif  // DECKLAND_BENCH_HAVE_OPENCV
