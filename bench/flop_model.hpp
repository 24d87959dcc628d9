// bench/flop_model.hpp — hand-counted floating-point operations of deckland's routines.
//
// Conventions (bench/README.md explains each count):
//   add, sub, mul = 1 flop; a multiply-add = 2; div and sqrt = 1 each;
//   sin, cos, exp, expm1, atan2, acos = kTranscendental = 20 flops (a
//   degree-~10 polynomial by Horner after range reduction); comparisons,
//   abs, min/max, copies = 0.
// Where the code does redundant arithmetic, the count is the NECESSARY work
// of the same algorithm (same iterations, same steps): J^T J's upper
// triangle only, the known zeros of d(pixel)/dP and of [RX]x skipped, loop
// constants (cos of a fixed threshold) hoisted. So flops / peak is a lower
// bound on the time of any implementation of these algorithms on this
// machine, not just of this one. Counts that depend on data (LM iterations,
// rejected LM steps) are taken from the run: for the planar LM the counts
// refine_pose reports (count_refine below); for Joint the iterations reported
// by FusionResult, with one step attempt each (rejected attempts would only
// add: a lower bound).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "bench_scenes.hpp"
#include "deckland/core/so3.hpp"
#include "deckland/core/span.hpp"
#include "deckland/core/types.hpp"
#include "deckland/vision/planar_pose.hpp"
#include "deckland/vision/pnp_refine.hpp"
#include "deckland/vision/pose_fusion.hpp"
#include "deckland/vision/tag_observation.hpp"

namespace deckland::bench {

inline constexpr double kTranscendental = 20.0;

// ------------------------------------------------------------ building blocks
inline constexpr double kFlopsNormalize = 4;     // (u - cx) / fx, (v - cy) / fy
inline constexpr double kFlopsProject = 6;       // fx x / z + cx, fy y / z + cy
inline constexpr double kFlopsIsoPoint = 18;     // R p + t
inline constexpr double kFlopsMat3Mat3 = 45;     // 27 mul + 18 add
inline constexpr double kFlopsIsoIso = 63;       // R1 R2, R1 t2 + t1
inline constexpr double kFlopsIsoInverse = 18;   // R^T, -R^T t
inline constexpr double kFlopsTagCorner = 3;
inline constexpr double kFlopsQuatFromMat = 12;  // trace, sqrt, 1 div, 3 differences scaled
inline constexpr double kFlopsQuatToMat = 27;
inline constexpr double kFlopsSo3Exp = 133;      // |w|^2, sqrt, sin, cos, a, b, W^2 (45), I + aW + bW^2
inline constexpr double kFlopsSo3Log = 56;       // quaternion (12), normalise (13), |v|, atan2, scale
inline constexpr double kFlopsLdlt3 = 14, kFlopsLdlt3Solve = 15;
inline constexpr double kFlopsLdlt6 = 100, kFlopsLdlt6Solve = 66;
/// Eigen's JacobiSVD of a 3x3 (square: no QR preconditioner): 9 div to
/// scale; per 2x2 Jacobi rotation 114 flops (its 2x2 SVD 41, the rotation
/// applied to two rows and two columns of the work matrix and to U and V:
/// 4 x 18); counted at 2 sweeps of 3 rotations (the minimum to reach double
/// precision from a non-diagonal matrix; real runs may take more); 3 to
/// rescale. project_to_rotation adds U V^T (45), det (17), U D V^T (90).
inline constexpr double kFlopsSvd3 = 9 + 6 * 114 + 3;
inline constexpr double kFlopsProjectToRotation = kFlopsSvd3 + 45 + 17 + 90;

/// One corner of the LM normal equations (detail::reprojection_normal_equations):
/// R X (15) + t (3), 1/z (1), x/z, y/z (2), residual (6), |r|^2 (3),
/// d(pixel)/dP with its two zeros (4), -d(pixel)/dP [RX]x with the zeros (12),
/// J^T J upper triangle 21 x (2 mul + 2 add) (84), J^T r 6 x 4 (24),
/// cost and sum of squares (2). (As coded — dense 6x6, weights multiplied
/// in — it is 271.)
inline constexpr double kFlopsLmCorner = 15 + 3 + 1 + 2 + 6 + 3 + 4 + 12 + 84 + 24 + 2;
inline constexpr double kFlopsLmCornerAsCoded = 271;
/// One LM step attempt: damped normal matrix (18), LDLT (100) and solve (66),
/// -delta (6), exp (133), R_new (45), t_new (3), |delta| (12), tests (4).
inline constexpr double kFlopsLmAttempt = 18 + kFlopsLdlt6 + kFlopsLdlt6Solve + 6 + kFlopsSo3Exp + 45 + 3 + 12 + 4;
/// One Newton decrement g^T H^-1 g after an accepted step: LDLT (100), solve (66), dot (11).
inline constexpr double kFlopsLmDecrement = kFlopsLdlt6 + kFlopsLdlt6Solve + 11;
/// End of refine_pose: re-orthonormalise via a quaternion (12 + 13 + 27), rms (3).
inline constexpr double kFlopsLmFinish = kFlopsQuatFromMat + 13 + kFlopsQuatToMat + 3;

struct RefineCount {
  int evaluations = 0;  ///< passes over the points (normal equations)
  int attempts = 0;     ///< LM step attempts (accepted or not)
  int decrements = 0;   ///< Newton decrements (LDLT 6x6 and solve, g^T x: 100 + 66 + 11)
};

/// refine_pose's work on these inputs: it counts its own passes, attempts and decrements.
inline RefineCount count_refine(const PinholeCamera<double>& cam, const Vec3<double>* X, const Vec2<double>* u, int n,
                                const Transform3<double>& camera_T_model, const RefineParams<double>& p) {
  Transform3<double> T = camera_T_model;
  const RefineResult<double> rr = refine_pose<double>(cam, X, u, n, T, p);
  RefineCount c;
  c.evaluations = rr.evaluations;
  c.attempts = rr.attempts;
  c.decrements = rr.decrements;
  return c;
}

/// Joint's LM from its reported iterations over n_pts corners: (1 + iterations) passes, one
/// attempt and (but for the last) one Newton decrement per iteration, the end.
[[nodiscard]] inline double joint_lm_flops(int iterations, int n_pts) {
  return (1 + iterations) * n_pts * kFlopsLmCorner + iterations * kFlopsLmAttempt +
         std::max(iterations - 1, 0) * kFlopsLmDecrement + kFlopsLmFinish;
}

[[nodiscard]] inline double refine_flops(const RefineCount& c, int n_points) {
  return c.evaluations * n_points * kFlopsLmCorner + c.attempts * kFlopsLmAttempt + c.decrements * kFlopsLmDecrement +
         kFlopsLmFinish;
}

// ------------------------------------------------------------ planar pose
/// check_corners: shoelace area (17), per corner two edges, cross, |e0| |e1|, test (18 x 4).
inline constexpr double kFlopsCheckCorners = 17 + 4 * 18;
/// square_homography: the 16 products of A, PartialPivLU 8x8 (sum_k (8-k) div + 2 (8-k)^2 = 308),
/// determinant (7), solve (forward 56 + back 64).
inline constexpr double kFlopsSquareHomography = 16 + 308 + 7 + 120;
/// ippe_rotations: Rv (87), A = B^-1 J (28), gamma (24), M and b0, b1 (17), per solution the third
/// column (11), project_to_rotation, Rv * (45).
inline constexpr double kFlopsIppe = 87 + 28 + 24 + 17 + 2 * (11 + kFlopsProjectToRotation + 45);
/// plane_translation: per point R X (15), -b (2), A (R X) (4), A^T A's 6 distinct entries (9: the
/// structure [I | -x]), A^T b (5), accumulate (3); LDLT 3x3 and solve.
inline constexpr double kFlopsPlaneTranslation = 4 * (15 + 2 + 4 + 9 + 5 + 3) + kFlopsLdlt3 + kFlopsLdlt3Solve;
/// Unrefined reprojection RMS of one solution: 4 x (R X + t, project, |d|^2, +) + sqrt, /8.
inline constexpr double kFlopsPlanarRms = 4 * (kFlopsIsoPoint + kFlopsProject + 5 + 1) + 2;
/// Everything of solve_planar_pose before the per-solution work.
inline constexpr double kFlopsPlanarCommon =
    kFlopsCheckCorners + 4 * kFlopsNormalize + 4 * kFlopsTagCorner + kFlopsSquareHomography + 13 + kFlopsIppe;

[[nodiscard]] inline double planar_pose_flops(const std::array<Vec2<double>, 4>& corners_px, double size_m,
                                              const PlanarPoseParams<double>& p, RefineCount* total = nullptr) {
  double f = kFlopsPlanarCommon + 2 * kFlopsPlaneTranslation;
  if (!p.refine) return f + 2 * kFlopsPlanarRms;
  // the two IPPE starting poses are the unrefined solutions
  PlanarPoseParams<double> q = p;
  q.refine = false;
  const PlanarPoseResult<double> r = solve_planar_pose<double>(corners_px, size_m, PinholeCamera<double>{}, q);
  std::array<Vec3<double>, 4> X;
  for (int i = 0; i < 4; ++i) X[static_cast<std::size_t>(i)] = tag_corner<double>(i, size_m);
  for (const auto& s : r.solutions) {
    const RefineCount c =
        count_refine(PinholeCamera<double>{}, X.data(), corners_px.data(), 4, s.camera_T_tag, p.refine_params);
    f += refine_flops(c, 4);
    if (total != nullptr) {
      total->evaluations += c.evaluations;
      total->attempts += c.attempts;
      total->decrements += c.decrements;
    }
  }
  return f;
}

// ------------------------------------------------------------ fusion
/// examine() per valid tag beyond its planar pose: image bounds (16), area (17),
/// tag_T_platform (18), both candidates (2 x (63 + 12)).
inline constexpr double kFlopsExamineTag = 16 + 17 + kFlopsIsoInverse + 2 * (kFlopsIsoIso + kFlopsQuatFromMat);
/// evaluate(): per corner of a valid tag, as coded up to the residual (tag corner, platform_T_tag,
/// R, + t, 1/z, project, |d|^2, +: 52); per corner of a used tag the 2x6 Jacobian (10 + 12) and the
/// upper triangle of J^T J (84); per tag sqrt and div (2).
inline constexpr double kFlopsEvalCorner = 3 + 18 + 15 + 3 + 1 + kFlopsProject + 5 + 1;
inline constexpr double kFlopsEvalUsedCorner = 10 + 12 + 84;
/// regularised_inverse: eps (2), diagonal (6), LDLT 6x6, solve for 6 columns, symmetrise (72).
inline constexpr double kFlopsRegularisedInverse = 8 + kFlopsLdlt6 + 6 * kFlopsLdlt6Solve + 72;
/// consensus_mean: per used tag the chordal sum (19); the mean (9 div + SVD projection); per used
/// corner normalise (4), corner in the platform frame (21), R (15), A^T A (9), A^T b (12); LDLT 3x3.
[[nodiscard]] inline double consensus_mean_flops(int n_used) {
  return 19.0 * n_used + 9 + kFlopsProjectToRotation + 4.0 * n_used * (4 + 21 + 15 + 9 + 12) + kFlopsLdlt3 +
         kFlopsLdlt3Solve;
}
[[nodiscard]] inline double evaluate_flops(int n_valid, int n_used) {
  return 4.0 * n_valid * kFlopsEvalCorner + 4.0 * n_used * kFlopsEvalUsedCorner + 2.0 * n_valid + 3;
}
/// finish_linear: per used tag dt (3), [tag translation given R (18)], so3_log of R_i R^T (45 + 56),
/// two weighted outer products (42), sums (3); spread (24); evaluate; covariance (inverse + 72).
[[nodiscard]] inline double finish_linear_flops(int n_valid, int n_used, bool use_tag_rotations) {
  return n_used * (3 + (use_tag_rotations ? 0 : 18) + 45 + kFlopsSo3Log + 42 + 3) + 24 +
         evaluate_flops(n_valid, n_used) + kFlopsRegularisedInverse + 72;
}
/// fuse_robust beyond examine: the hypothesis search, 2 n^2 rotation tests |<qa, qb>| (7 each, the
/// cos of the fixed threshold hoisted) — the translation tests that follow a passed rotation test
/// are not counted; select_inliers twice (2 x 2n tests); consensus_mean twice; quaternion of the mean.
[[nodiscard]] inline double robust_core_flops(int n_valid, int n_used) {
  return 2.0 * n_valid * n_valid * 7 + 2 * (2.0 * n_valid * 7) + 2 * consensus_mean_flops(n_used) + kFlopsQuatFromMat;
}

[[nodiscard]] inline double fusion_flops(const PoseFusion<double>& fusion, const sim::GeometricCamera::Observations& obs,
                                         FusionMethod method, const Transform3<double>* prior = nullptr) {
  const auto res = fusion.fuse(Span<TagObservation<double>>(obs.data(), obs.size()), method, prior);
  if (res.seed == JointSeed::Prior || res.seed == JointSeed::LargestTag) {
    // Joint's direct path: per valid tag the image bounds (16) and check_corners; gather (21 per
    // corner); [the largest tag's unrefined planar pose and its candidates (2 x 63)]; the LM
    // (joint_lm_flops; the iterations of a failed first seed included, its fit check not); the
    // fit check of every tag (4 x (21 + 18 + 6 + 6) + 2); evaluate; covariance.
    const int n_valid = res.n_used;
    const int n_pts = 4 * n_valid;
    double f = n_valid * (16 + kFlopsCheckCorners) + 21.0 * n_pts + joint_lm_flops(res.iterations, n_pts) +
               n_valid * (4 * (21 + 18 + 6 + 6) + 2) + evaluate_flops(n_valid, n_valid) + 5 +
               kFlopsRegularisedInverse + 36;
    if (res.seed == JointSeed::LargestTag) {
      std::size_t big = 0;
      for (std::size_t i = 1; i < obs.size(); ++i) {
        if (signed_area_px<double>(obs[i].corners_px) > signed_area_px<double>(obs[big].corners_px)) big = i;
      }
      PlanarPoseParams<double> pq = fusion.params().planar;
      pq.refine = false;
      f += planar_pose_flops(obs[big].corners_px, fusion.layout().find(obs[big].id)->size_m, pq) + kFlopsIsoInverse +
           2 * kFlopsIsoIso;
    }
    return f;
  }
  PlanarPoseParams<double> pp = fusion.params().planar;
  pp.refine = method != FusionMethod::Joint;
  int n_valid = 0;
  double f = 0.0;
  for (const auto& o : obs) {
    const auto* spec = fusion.layout().find(o.id);
    if (spec == nullptr) continue;
    f += planar_pose_flops(o.corners_px, spec->size_m, pp) + kFlopsExamineTag;
    ++n_valid;
  }
  const int n_used = res.n_used;
  switch (method) {
    case FusionMethod::PaperLinear:
      // Eq. 2 numerator and Eq. 3 (33 per tag), the division (16), the projection onto SO(3)
      f += 33.0 * n_valid + 16 + kFlopsProjectToRotation + finish_linear_flops(n_valid, n_used, true);
      break;
    case FusionMethod::Robust: f += robust_core_flops(n_valid, n_used) + finish_linear_flops(n_valid, n_used, false); break;
    case FusionMethod::Joint: {
      f += robust_core_flops(n_valid, n_used);
      const int n_pts = 4 * n_used;
      // gather (21 per corner); the LM (joint_lm_flops); one re-selection (per tag
      // 4 x (21 + 18 + 6 + 6) + 2, quaternion, 14); evaluate; covariance.
      f += 21.0 * n_pts + joint_lm_flops(res.iterations, n_pts);
      f += n_valid * (4 * (21 + 18 + 6 + 6) + 2 + 14) + kFlopsQuatFromMat;
      f += evaluate_flops(n_valid, n_used) + 5 + kFlopsRegularisedInverse + 36;
      break;
    }
  }
  return f;
}

// ------------------------------------------------------------ estimation
/// HeaveFilter::predict over one step (dt < 0.25 s, so one sub-step) with a known acceleration, the
/// Singer model (4 states, the fourth identically 0: the matrices are 4x4): beta, q_a (4); Phi(h) e_a by
/// the series branch (phi1, phi2: 18) and exp (+20): 45; F and the input (5); closed-form Q of the
/// vehicle noise (10); 3 Gauss-Legendre nodes and weights (15); per node the response (45), weight
/// (1), g g^T scaled and added (48); x = F x + b (32); P = F P F^T + Q (240); symmetrise (32); the
/// trapezoidal input (2); and the same three again (304) for the state without the newest range
/// reading, carried alongside while that reading is retractable (range_retract_window_s: at 30 Hz,
/// always).
inline constexpr double kFlopsHeaveRetractable = 32 + 240 + 32;
inline constexpr double kFlopsHeavePredict =
    4 + 45 + 5 + 10 + 15 + 3 * (45 + 1 + 48) + 32 + 240 + 32 + 2 + kFlopsHeaveRetractable;
/// The same with DeckAccelModel::SecondOrder, at 30 Hz: A, Qc (12); |A| h and one halving to |A t| <= 0.5
/// (16 + 4); the 8x8 Van Loan block with the noise normalised (64 + 64 + 16); expm's 1-norm (64 + 8)
/// and its one halving (65); 12 Horner terms, each an 8x8 product (960), the scaling (64) and the
/// identity (8): 12 * 1032; expm's one squaring (960); Q = F G (224) and its symmetrise (32); one
/// doubling: F Q F^T + Q (240), symmetrise (32), F^2 (112); Q times the noise scale (16); then x = F x + b,
/// P = F P F^T + Q, symmetrise and the input as above (306); the retractable state's three (304).
inline constexpr double kFlopsHeavePredictSecondOrder = 12 + 20 + 144 + 72 + 65 + 12 * 1032 + 960 + 224 + 32 + 240 +
                                                        32 + 112 + 16 + 32 + 240 + 32 + 2 + kFlopsHeaveRetractable;
/// HeaveFilter::update_range at the stamp of the last predict (no propagation): cos(tilt) (20),
/// sd (3 + 1), range * c, sd^2 (2); S, y, NIS (4); K (4 div); x += K y (8); A = I - K e^T (4);
/// Joseph form A P A^T (224) + K R K^T (36); symmetrise (32); ln S for the retraction's score (20).
inline constexpr double kFlopsHeaveUpdate = 20 + 4 + 2 + 4 + 4 + 8 + 4 + 224 + 36 + 32 + 20;
/// DeckPredictor (Order 24) per new grid sample: interpolation (6), mean and variance (7); RLS:
/// P phi (24 x 24 MAC = 1152), phi^T P phi (48), gain (24 div), prediction error (48), coefficients
/// (48), P's rank-1 update on its upper triangle (300 x 3; no symmetrising pass), trace (23);
/// the scheduled 1-s self-check prediction (10 steps x 24 MAC = 480) and its error (8).
inline constexpr double kFlopsDeckGridSample = 6 + 7 + 1152 + 48 + 24 + 48 + 48 + 900 + 23 + 480 + 8;
/// DeckPredictor::predict k steps ahead: (k + 1) AR steps of 24 MAC, interpolation (8).
[[nodiscard]] inline double deck_predict_flops(int k) { return (k + 1) * 48.0 + 8; }

}  // namespace deckland::bench
