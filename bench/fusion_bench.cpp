// bench/fusion_bench.cpp — multi-tag fusion per method and the planar pose of one tag.
//
// Inputs: bench_scenes.hpp (reference pad, 640x480, fx = fy = 530, 0.5 px
// noise; 1, 4, 8, 13 tags). Each iteration fuses one frame, cycling through
// the scene's noise draws. Counters: tags used, LM iterations (Joint) and the
// hand-counted floating-point operations of the call (flops, see
// bench/flop_model.hpp and bench/README.md).
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstddef>

#include "bench_scenes.hpp"
#include "flop_model.hpp"
#include "deckland/core/so3.hpp"
#include "deckland/vision/planar_pose.hpp"
#include "deckland/vision/pnp_refine.hpp"
#include "deckland/vision/pose_fusion.hpp"

namespace {

using deckland::FusionMethod;
namespace bench = deckland::bench;

// `with_prior`: Joint given a frame-old prior (the controller passes the previous frame's pose):
// the true pose moved by 3 cm and 0.02 rad, as in DetectJoint_Adaptive. Joint's counters:
// seed_largest_tag / seed_prior, the fraction of frames its LM ran on the direct path.
void fusion_bench(benchmark::State& state, FusionMethod method, bool with_prior = false) {
  const int n = static_cast<int>(state.range(0));
  const bench::Scene& sc = bench::scene(n);
  const deckland::PoseFusion<double> fusion(bench::pad(), bench::camera());
  const deckland::Transform3<double> prior_pose = bench::frame_old_prior(sc);
  const deckland::Transform3<double>* prior = with_prior ? &prior_pose : nullptr;
  const deckland::JointSeed direct_seed = with_prior ? deckland::JointSeed::Prior : deckland::JointSeed::LargestTag;
  std::size_t k = 0;
  double used = 0.0, iterations = 0.0, calls = 0.0, direct = 0.0;
  for (auto _ : state) {
    const auto& f = sc.frames[k];
    auto r = fusion.fuse(deckland::Span<deckland::TagObservation<double>>(f.data(), f.size()), method, prior);
    benchmark::DoNotOptimize(r);
    used += r.n_used;
    iterations += r.iterations;
    direct += r.seed == direct_seed ? 1.0 : 0.0;
    calls += 1.0;
    k = (k + 1) % bench::kFrames;
  }
  // The flop model over the scene's frames (LM counts: FusionResult::iterations).
  double flops = 0.0;
  for (const auto& f : sc.frames) flops += bench::fusion_flops(fusion, f, method, prior);
  state.counters["tags_used"] = used / calls;
  state.counters["lm_iterations"] = iterations / calls;
  if (method == FusionMethod::Joint) state.counters[with_prior ? "seed_prior" : "seed_largest_tag"] = direct / calls;
  state.counters["flops"] = flops / static_cast<double>(bench::kFrames);
}

void BM_Fusion_PaperLinear(benchmark::State& state) { fusion_bench(state, FusionMethod::PaperLinear); }
void BM_Fusion_Robust(benchmark::State& state) { fusion_bench(state, FusionMethod::Robust); }
void BM_Fusion_Joint(benchmark::State& state) { fusion_bench(state, FusionMethod::Joint); }
void BM_Fusion_JointPrior(benchmark::State& state) { fusion_bench(state, FusionMethod::Joint, true); }
BENCHMARK(BM_Fusion_PaperLinear)->Arg(1)->Arg(4)->Arg(8)->Arg(13);
BENCHMARK(BM_Fusion_Robust)->Arg(1)->Arg(4)->Arg(8)->Arg(13);
BENCHMARK(BM_Fusion_Joint)->Arg(1)->Arg(4)->Arg(8)->Arg(13);
BENCHMARK(BM_Fusion_JointPrior)->Arg(1)->Arg(4)->Arg(8)->Arg(13);

// One 0.30 m tag (id 10) seen from 3 m (about 53 px): both IPPE poses, with and
// without the LM refinement of each on its 4 corners.
void planar_bench(benchmark::State& state, bool refine) {
  const bench::Scene& sc = bench::scene(8);
  deckland::PlanarPoseParams<double> p;
  p.refine = refine;
  const double size = bench::pad().find(bench::kPlanarTagId)->size_m;
  std::size_t k = 0;
  for (auto _ : state) {
    const auto& corners = bench::tag_in(sc.frames[k], bench::kPlanarTagId).corners_px;
    auto r = deckland::solve_planar_pose<double>(corners, size, bench::camera(), p);
    benchmark::DoNotOptimize(r);
    k = (k + 1) % bench::kFrames;
  }
  double flops = 0.0;
  bench::RefineCount c;
  for (const auto& f : sc.frames) {
    flops += bench::planar_pose_flops(bench::tag_in(f, bench::kPlanarTagId).corners_px, size, p, &c);
  }
  state.counters["flops"] = flops / static_cast<double>(bench::kFrames);
  if (refine) {  // per LM run (two per call: one per IPPE solution)
    state.counters["lm_evaluations"] = c.evaluations / (2.0 * bench::kFrames);
    state.counters["lm_attempts"] = c.attempts / (2.0 * bench::kFrames);
  }
}
void BM_PlanarPose_NoRefine(benchmark::State& state) { planar_bench(state, false); }
void BM_PlanarPose_Refine(benchmark::State& state) { planar_bench(state, true); }
BENCHMARK(BM_PlanarPose_NoRefine);
BENCHMARK(BM_PlanarPose_Refine);

// The nearest rotation by 3x3 SVD (core/so3.hpp), which every method calls
// several times per tag: listed to explain the fusion numbers. Input: the
// mean of four rotations 0.05 rad apart (what a chordal mean projects).
void BM_ProjectToRotation(benchmark::State& state) {
  deckland::Mat3<double> M = deckland::Mat3<double>::Zero();
  for (int i = 0; i < 4; ++i) {
    const double d = 0.05 * (i - 1.5);
    M += 0.25 * deckland::so3_exp<double>(deckland::Vec3<double>(0.3 + d, -0.2 - d, 0.1 + 0.5 * d));
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(M);
    auto R = deckland::project_to_rotation<double>(M);
    benchmark::DoNotOptimize(R);
  }
  state.counters["flops"] = bench::kFlopsProjectToRotation;
}
BENCHMARK(BM_ProjectToRotation);

// The joint LM alone (vision/pnp_refine.hpp, Huber 2 px, as Joint calls it)
// on the 52 corners of the 13-tag frame, from the true pose moved by 2 cm
// and 0.02 rad: the per-corner cost of the accurate mode.
void BM_RefinePose_52Corners(benchmark::State& state) {
  const bench::Scene& sc = bench::scene(13);
  std::array<std::array<deckland::Vec3<double>, 52>, bench::kFrames> X;
  std::array<std::array<deckland::Vec2<double>, 52>, bench::kFrames> u;
  for (std::size_t k = 0; k < bench::kFrames; ++k) {
    std::size_t n = 0;
    for (const auto& o : sc.frames[k]) {
      const auto* spec = bench::pad().find(o.id);
      for (int c = 0; c < 4; ++c, ++n) {
        X[k][n] = spec->platform_T_tag * deckland::tag_corner<double>(c, spec->size_m);
        u[k][n] = o.corners_px[static_cast<std::size_t>(c)];
      }
    }
  }
  deckland::Transform3<double> seed = sc.camera_T_platform;
  seed.linear() = deckland::so3_exp<double>(deckland::Vec3<double>(0.02, -0.01, 0.01)) * seed.linear();
  seed.translation() += deckland::Vec3<double>(0.02, -0.01, 0.015);
  deckland::RefineParams<double> rp;
  rp.huber_px = 2.0;
  std::size_t k = 0;
  double iterations = 0.0;
  for (auto _ : state) {
    deckland::Transform3<double> T = seed;
    const auto r = deckland::refine_pose<double>(bench::camera(), X[k].data(), u[k].data(), 52, T, rp);
    benchmark::DoNotOptimize(T);
    iterations += r.iterations;
    k = (k + 1) % bench::kFrames;
  }
  bench::RefineCount total;
  double flops = 0.0;
  for (std::size_t i = 0; i < bench::kFrames; ++i) {
    const bench::RefineCount c = bench::count_refine(bench::camera(), X[i].data(), u[i].data(), 52, seed, rp);
    flops += bench::refine_flops(c, 52);
    total.evaluations += c.evaluations;
    total.attempts += c.attempts;
  }
  state.counters["lm_iterations"] = iterations / static_cast<double>(state.iterations());
  state.counters["lm_evaluations"] = total.evaluations / static_cast<double>(bench::kFrames);
  state.counters["lm_attempts"] = total.attempts / static_cast<double>(bench::kFrames);
  state.counters["flops"] = flops / static_cast<double>(bench::kFrames);
}
BENCHMARK(BM_RefinePose_52Corners);

// std::cos of a double (libm): what agree() in pose_fusion.hpp pays on every
// call for a constant threshold.
void BM_StdCos(benchmark::State& state) {
  double x = 0.175;
  for (auto _ : state) {
    benchmark::DoNotOptimize(x);
    double c = std::cos(x);
    benchmark::DoNotOptimize(c);
  }
  state.counters["flops"] = bench::kTranscendental;
}
BENCHMARK(BM_StdCos);

}  // namespace
