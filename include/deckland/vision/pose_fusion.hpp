// deckland/vision/pose_fusion.hpp — where the pad is, from every tag the camera sees.
//
// Turns the tag observations of one frame into `camera_T_platform` (the pad
// frame in the optical camera frame, core/frames.hpp), reports which tags it
// used and why it rejected the others, and a 6x6 covariance in the order
// [dt (m), dtheta (rad)] of vision/pnp_refine.hpp (camera-frame translation,
// left-multiplied camera-frame rotation).
//
// Three methods (FusionMethod):
//  - PaperLinear  the paper's Eqs. 1-3 exactly: each tag's best planar pose
//                 (what libapriltag's estimate_tag_pose returns), carried to
//                 the pad centre (Eq. 1) and averaged as 4x4 matrices weighted
//                 by image area (Eqs. 2-3). Eq. 2's rotation block is not a
//                 rotation; the raw matrix is kept in `paper_matrix` and the
//                 pose reports its projection onto SO(3). No rejection.
//  - Robust       area weights; both planar solutions of every tag; the
//                 hypothesis most tags agree with picks each tag's solution
//                 and drops tags that agree with none (InconsistentPose);
//                 rotations averaged on SO(3) (weighted chordal mean); the
//                 translation by linear least squares over every used corner
//                 given that rotation (no lever-arm error from a small tag's
//                 own rotation, and depth from the whole pad's extent).
//  - Joint        Levenberg–Marquardt over the reprojection error of all four
//                 corners of every used tag (a bundle PnP), seeded by Robust,
//                 Huber-weighted; tags whose corners do not fit the joint pose
//                 are dropped, consistent ones re-admitted; the covariance is
//                 sigma^2 (J^T J)^-1 from the normal matrix.
//                 The direct path (joint_direct_seed, on by default) first
//                 runs the LM over every tag that passes the corner checks
//                 from one seed, when two or more tags pass: the prior (e.g.
//                 the previous frame's pose), or without one the best planar
//                 pose of the largest tag (then its second). Its result is
//                 kept only when the LM ends at a pose (as the consensus
//                 path's, possibly after joint_max_iterations) that every
//                 such tag fits (RMS < joint_reject_rms_px): the consensus
//                 would have kept the same tags. Otherwise (an outlier, a
//                 wrong seed) the frame is fused by the consensus path
//                 above. result.seed says which path delivered.
//
// fuse() is noexcept, allocates nothing and answers every bad input (empty
// set, unknown or duplicate id, NaN corners, degenerate corners, zero area) by
// a per-tag status and an overall status; its pose is always finite.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include <Eigen/Cholesky>

#include "deckland/core/covariance.hpp"
#include "deckland/core/so3.hpp"
#include "deckland/core/span.hpp"
#include "deckland/core/static_vector.hpp"
#include "deckland/core/status.hpp"
#include "deckland/core/types.hpp"
#include "deckland/vision/camera_model.hpp"
#include "deckland/vision/pad_layout.hpp"
#include "deckland/vision/planar_pose.hpp"
#include "deckland/vision/pnp_refine.hpp"
#include "deckland/vision/rotation_average.hpp"
#include "deckland/vision/tag_observation.hpp"

namespace deckland {

/// Eq. 1: the pad's pose seen through one tag, camera_T_platform = camera_T_tag * tag_T_platform, where
/// tag_T_platform is the inverse of the tag's place on the pad (PadLayout::tag_T_platform).
template <typename Scalar>
[[nodiscard]] inline Transform3<Scalar> pad_pose_from_tag_eq1(const Transform3<Scalar>& camera_T_tag,
                                                              const Transform3<Scalar>& tag_T_platform) noexcept {
  return camera_T_tag * tag_T_platform;
}

enum class FusionMethod : std::uint8_t { PaperLinear, Robust, Joint };

[[nodiscard]] constexpr const char* to_string(FusionMethod m) noexcept {
  switch (m) {
    case FusionMethod::PaperLinear: return "PaperLinear";
    case FusionMethod::Robust: return "Robust";
    case FusionMethod::Joint: return "Joint";
  }
  return "unknown";
}

/// Where Joint's LM started: the consensus of every tag's planar poses, or
/// the direct path's seed (the prior; the largest tag's planar pose).
enum class JointSeed : std::uint8_t { None, Consensus, Prior, LargestTag };

[[nodiscard]] constexpr const char* to_string(JointSeed s) noexcept {
  switch (s) {
    case JointSeed::None: return "None";
    case JointSeed::Consensus: return "Consensus";
    case JointSeed::Prior: return "Prior";
    case JointSeed::LargestTag: return "LargestTag";
  }
  return "unknown";
}

/// True for the three enumerators (a FusionMethod cast from a corrupt integer is not).
[[nodiscard]] constexpr bool valid_method(FusionMethod m) noexcept {
  return m == FusionMethod::PaperLinear || m == FusionMethod::Robust || m == FusionMethod::Joint;
}

template <typename Scalar_ = double>
struct FusionParams {
  using Scalar = Scalar_;
  FusionMethod method = FusionMethod::Joint;  ///< used by fuse() without an explicit method
  Scalar corner_sigma_px = Scalar(0.5);      ///< expected corner noise, px (covariance prior)
  /// Two pad-pose hypotheses agree when their rotations differ by less than
  /// this (rad) ...
  Scalar consensus_angle_rad = Scalar(0.35);
  /// ... and their pad origins by less than consensus_distance_m +
  /// consensus_distance_per_m * (distance to the pad) (m, m/m).
  Scalar consensus_distance_m = Scalar(0.05);
  Scalar consensus_distance_per_m = Scalar(0.08);
  /// A tag whose best planar pose reprojects worse than this is not a square
  /// in perspective (a bad detection): DegenerateGeometry, px.
  Scalar max_tag_rms_px = Scalar(3);
  /// A tag with a corner outside the image (or closer to its edge than this,
  /// px) is OutOfRange: libapriltag reports tags cut by the border with the
  /// missing corners extrapolated, often many pixels off.
  Scalar image_margin_px = Scalar(1);
  /// A single tag whose two solutions reproject within this ratio of each
  /// other is ambiguous (result.ambiguous) unless a prior decides.
  Scalar ambiguity_ratio = Scalar(2);
  /// Joint: Huber threshold on a corner's residual (px) and iterations.
  Scalar joint_huber_px = Scalar(2);
  int joint_max_iterations = 10;
  /// Joint: the LM stops when a step lowers the cost by at most this fraction
  /// of (1 + cost) (RefineParams::cost_tolerance).
  Scalar joint_cost_tolerance = Scalar(1e-8);
  /// Joint: a tag whose corners reproject (RMS) worse than this at the joint
  /// pose is dropped (InconsistentPose), px.
  Scalar joint_reject_rms_px = Scalar(3);
  /// Joint: try the LM from one seed first (the prior, else the largest
  /// tag's planar pose); the consensus path when a tag does not fit (see the top).
  bool joint_direct_seed = true;
  PlanarPoseParams<Scalar> planar{};

  /// nullptr when every field is valid, else the name of the first bad field
  /// ("method" for a value outside FusionMethod).
  [[nodiscard]] const char* validate() const noexcept {
    auto pos = [](Scalar v) { return std::isfinite(v) && v > Scalar(0); };
    auto nonneg = [](Scalar v) { return std::isfinite(v) && v >= Scalar(0); };
    if (!valid_method(method)) return "method";
    if (!pos(corner_sigma_px)) return "corner_sigma_px";
    if (!pos(consensus_angle_rad)) return "consensus_angle_rad";
    if (!nonneg(consensus_distance_m)) return "consensus_distance_m";
    if (!nonneg(consensus_distance_per_m)) return "consensus_distance_per_m";
    if (!(consensus_distance_m + consensus_distance_per_m > Scalar(0))) return "consensus_distance_m";
    if (!pos(max_tag_rms_px)) return "max_tag_rms_px";
    if (!nonneg(image_margin_px)) return "image_margin_px";
    if (!(std::isfinite(ambiguity_ratio) && ambiguity_ratio >= Scalar(1))) return "ambiguity_ratio";
    if (!nonneg(joint_huber_px)) return "joint_huber_px";
    if (joint_max_iterations < 1 || joint_max_iterations > 100) return "joint_max_iterations";
    if (!(std::isfinite(joint_cost_tolerance) && joint_cost_tolerance >= Scalar(0) && joint_cost_tolerance < Scalar(1)))
      return "joint_cost_tolerance";
    if (!pos(joint_reject_rms_px)) return "joint_reject_rms_px";
    if (!nonneg(planar.min_area_px2)) return "planar.min_area_px2";
    if (!(std::isfinite(planar.min_corner_sine) && planar.min_corner_sine >= Scalar(0) &&
          planar.min_corner_sine < Scalar(1)))
      return "planar.min_corner_sine";
    if (const char* f = planar.refine_params.validate()) {
      // the field's name under its group, as a constant string
      static constexpr const char* kNames[][2] = {{"max_iterations", "planar.refine_params.max_iterations"},
                                                  {"huber_px", "planar.refine_params.huber_px"},
                                                  {"step_tolerance", "planar.refine_params.step_tolerance"},
                                                  {"cost_tolerance", "planar.refine_params.cost_tolerance"},
                                                  {"initial_lambda", "planar.refine_params.initial_lambda"},
                                                  {"min_depth_m", "planar.refine_params.min_depth_m"}};
      for (const auto& n : kNames) {
        if (std::strcmp(f, n[0]) == 0) return n[1];
      }
      return "planar.refine_params";
    }
    return nullptr;
  }
};

/// What fusion did with one observation.
template <typename Scalar_ = double>
struct TagReport {
  using Scalar = Scalar_;
  int id = -1;
  Status status = Status::NotInitialized;  ///< Ok = used; otherwise why it was not
  Scalar area_px2 = Scalar(0);             ///< image area (the paper's a_i)
  int solution = -1;  ///< planar solution used (0 = best reprojection), -1 = none (also: Joint's direct path)
  Scalar rms_px = Scalar(0);               ///< corner reprojection RMS at the fused pose, px
};

template <typename Scalar_ = double, std::size_t MaxTags_ = 32>
struct FusionResult {
  using Scalar = Scalar_;
  static constexpr std::size_t MaxTags = MaxTags_;
  Status status = Status::NotInitialized;  ///< Ok, or why there is no pose
  FusionMethod method = FusionMethod::Joint;
  Transform3<Scalar> camera_T_platform = Transform3<Scalar>::Identity();  ///< always finite
  Mat6<Scalar> covariance = Mat6<Scalar>::Identity();  ///< [dt (m), dtheta (rad)], camera frame
  Mat4<Scalar> paper_matrix = Mat4<Scalar>::Identity();  ///< PaperLinear: Eq. 2 as published
  int n_used = 0;
  bool ambiguous = false;                ///< one tag, two solutions explaining it alike, no prior
  Scalar reproj_rms_px = Scalar(0);      ///< over the corners of the used tags
  int iterations = 0;                    ///< Joint: LM iterations
  JointSeed seed = JointSeed::None;      ///< Joint: where its LM started (None for the other methods)
  std::size_t n_dropped = 0;             ///< observations beyond MaxTags (not examined)
  StaticVector<TagReport<Scalar>, MaxTags> tags;  ///< one per examined observation, in input order

  [[nodiscard]] bool ok() const noexcept { return status == Status::Ok; }
  [[nodiscard]] bool used(int id) const noexcept {
    for (const auto& t : tags) {
      if (t.id == id && t.status == Status::Ok) return true;
    }
    return false;
  }
};

template <typename Scalar_ = double, std::size_t MaxTags_ = 32>
class PoseFusion {
 public:
  using Scalar = Scalar_;
  static constexpr std::size_t MaxTags = MaxTags_;
  using Layout = PadLayout<Scalar, MaxTags>;
  using Observation = TagObservation<Scalar>;
  using Result = FusionResult<Scalar, MaxTags>;
  using Params = FusionParams<Scalar>;

  PoseFusion(const Layout& layout, const PinholeCamera<Scalar>& camera, const Params& params = {}) noexcept
      : layout_(layout),
        camera_(camera),
        params_(params),
        cos_half_consensus_(std::cos(params.consensus_angle_rad / Scalar(2))) {
    if (layout_.status() != Status::Ok || layout_.empty()) {
      config_status_ = Status::InvalidLayout;
    } else if (!camera_.valid() || params_.validate() != nullptr) {
      config_status_ = Status::InvalidParams;
    }
  }

  /// Ok, InvalidLayout or InvalidParams (then fuse() always returns it).
  [[nodiscard]] Status config_status() const noexcept { return config_status_; }
  [[nodiscard]] const Layout& layout() const noexcept { return layout_; }
  [[nodiscard]] const PinholeCamera<Scalar>& camera() const noexcept { return camera_; }
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// Fuses one frame with params().method.
  [[nodiscard]] Result fuse(Span<Observation> obs, const Transform3<Scalar>* prior = nullptr) const noexcept {
    return fuse(obs, params_.method, prior);
  }

  /// Fuses one frame. `prior` (optional, e.g. the previous frame's pose
  /// carried forward) decides between the two solutions of a lone tag and
  /// breaks ties between hypotheses. A `method` outside FusionMethod (a
  /// corrupt cast) is refused with InvalidParams: nothing examined (no tag
  /// reports), the identity pose, n_used = 0.
  [[nodiscard]] Result fuse(Span<Observation> obs, FusionMethod method,
                            const Transform3<Scalar>* prior = nullptr) const noexcept {
    Result res;
    res.method = method;
    if (config_status_ != Status::Ok) {
      res.status = config_status_;
      return res;
    }
    if (!valid_method(method)) {
      res.status = Status::InvalidParams;
      return res;
    }
    if (obs.empty()) {
      res.status = Status::EmptyInput;
      return res;
    }
    if (prior != nullptr && !(prior->matrix().allFinite() && is_rotation<Scalar>(prior->linear(), Scalar(1e-3)))) {
      prior = nullptr;  // a bad prior is ignored, never trusted
    }
    if (method == FusionMethod::Joint && params_.joint_direct_seed) {
      Work w;
      examine(obs, PlanarMode::None, res, w);
      if (w.n_valid == 0) return finish(res, first_failure(res));
      if (fuse_joint_direct(res, w, prior)) return finish(res, Status::Ok);
      res = Result{};  // a tag does not fit, or no seed: the consensus path
      res.method = method;
    }
    Work w;
    examine(obs, method == FusionMethod::Joint ? PlanarMode::Unrefined : PlanarMode::Refined, res, w);
    if (w.n_valid == 0) return finish(res, first_failure(res));
    res.status = Status::Ok;
    switch (method) {
      case FusionMethod::PaperLinear: fuse_paper_linear(res, w); break;
      case FusionMethod::Robust: fuse_robust(res, w, prior); break;
      case FusionMethod::Joint:
        fuse_robust(res, w, prior);
        if (res.status == Status::Ok) fuse_joint(res, w);
        break;
    }
    return finish(res, res.status);
  }

 private:
  enum class PlanarMode : std::uint8_t { None, Unrefined, Refined };

  // The overall status; a failed or non-finite result gets the identity pose.
  static Result& finish(Result& res, Status status) noexcept {
    res.status = status;
    if (res.status == Status::Ok && !(res.camera_T_platform.matrix().allFinite() && res.covariance.allFinite())) {
      res.status = Status::NonFinite;
    }
    if (res.status != Status::Ok) {
      res.camera_T_platform.setIdentity();
      res.covariance.setIdentity();
      res.n_used = 0;
    }
    return res;
  }

  struct Candidate {
    Transform3<Scalar> camera_T_platform;
    Quat<Scalar> q;  // of camera_T_platform's rotation, for fast comparisons
  };
  struct TagWork {
    int layout_index = -1;
    bool valid = false;   // passed the per-tag checks
    bool inlier = false;  // used in the current estimate
    int chosen = 0;
    Scalar weight = Scalar(0);
    PlanarPoseResult<Scalar> planar;
    std::array<Candidate, 2> cand;
  };
  struct Work {
    std::array<TagWork, MaxTags> tag{};
    Span<Observation> obs;
    std::size_t n = 0;
    int n_valid = 0;
    bool planar = true;  // the planar poses (and candidates) were solved
  };

  static Status first_failure(const Result& res) noexcept {
    for (const auto& t : res.tags) {
      if (t.status != Status::Ok) return t.status;
    }
    return Status::EmptyInput;
  }

  // Per-tag checks, both planar solutions and their pad-pose candidates
  // (PlanarMode::None: the corner checks only, every valid tag an inlier).
  void examine(Span<Observation> obs, PlanarMode mode, Result& res, Work& w) const noexcept {
    w.obs = obs;
    w.n = std::min(obs.size(), MaxTags);
    w.planar = mode != PlanarMode::None;
    res.n_dropped = obs.size() - w.n;
    PlanarPoseParams<Scalar> pp = params_.planar;
    pp.refine = mode == PlanarMode::Refined;
    for (std::size_t i = 0; i < w.n; ++i) {
      const Observation& o = obs[i];
      TagReport<Scalar> rep;
      rep.id = o.id;
      TagWork& tw = w.tag[i];
      tw.layout_index = layout_.index_of(o.id);
      if (tw.layout_index < 0) {
        rep.status = Status::UnknownTagId;
      } else {
        rep.status = Status::Ok;
        for (std::size_t j = 0; j < w.n; ++j) {
          if (j != i && obs[j].id == o.id) rep.status = Status::DuplicateTagId;
        }
      }
      if (rep.status == Status::Ok) {
        for (const auto& c : o.corners_px) {
          if (c.allFinite() && !camera_.contains(c, params_.image_margin_px)) rep.status = Status::OutOfRange;
        }
      }
      if (rep.status == Status::Ok) {
        rep.status = mode == PlanarMode::None ? check_corners<Scalar>(o.corners_px, pp) : solve_candidates(tw, o, pp);
      }
      if (rep.status == Status::Ok) {
        rep.area_px2 = signed_area_px<Scalar>(o.corners_px);
        tw.valid = true;
        tw.inlier = mode == PlanarMode::None;
        tw.weight = rep.area_px2;
        ++w.n_valid;
      }
      static_cast<void>(res.tags.push_back(rep));
    }
  }

  // A tag's planar poses and its two pad-pose candidates; DegenerateGeometry when even the best
  // one reprojects worse than max_tag_rms_px.
  Status solve_candidates(TagWork& tw, const Observation& o, const PlanarPoseParams<Scalar>& pp) const noexcept {
    const auto& spec = layout_[static_cast<std::size_t>(tw.layout_index)];
    const Transform3<Scalar>& tag_T_platform = layout_.tag_T_platform(static_cast<std::size_t>(tw.layout_index));
    tw.planar = solve_planar_pose<Scalar>(o.corners_px, spec.size_m, camera_, pp);
    if (tw.planar.status != Status::Ok) return tw.planar.status;
    if (!(tw.planar.solutions[0].rms_px <= params_.max_tag_rms_px)) return Status::DegenerateGeometry;
    for (std::size_t s = 0; s < 2; ++s) {
      tw.cand[s].camera_T_platform = pad_pose_from_tag_eq1(tw.planar.solutions[s].camera_T_tag, tag_T_platform);
      tw.cand[s].q = Quat<Scalar>(tw.cand[s].camera_T_platform.linear());
    }
    return Status::Ok;
  }

  [[nodiscard]] bool agree(const Quat<Scalar>& qa, const Vec3<Scalar>& ta, const Quat<Scalar>& qb,
                           const Vec3<Scalar>& tb) const noexcept {
    // |angle| < a  <=>  |<qa, qb>| > cos(a / 2)
    if (std::abs(qa.dot(qb)) < cos_half_consensus_) return false;
    const Scalar range = Scalar(0.5) * (ta.norm() + tb.norm());
    const Scalar d = params_.consensus_distance_m + params_.consensus_distance_per_m * range;
    return (ta - tb).squaredNorm() < d * d;
  }

  // Eqs. 1-3: camera_T_platform_i (Eq. 1, pad_pose_from_tag_eq1, solve_candidates) averaged as 4x4 with area weights.
  void fuse_paper_linear(Result& res, Work& w) const noexcept {
    Mat4<Scalar> sum = Mat4<Scalar>::Zero();
    Scalar wsum = Scalar(0);
    for (std::size_t i = 0; i < w.n; ++i) {
      TagWork& tw = w.tag[i];
      if (!tw.valid) continue;
      tw.inlier = true;
      tw.chosen = 0;
      sum.noalias() += tw.weight * tw.cand[0].camera_T_platform.matrix();  // Eq. 2 numerator
      wsum += tw.weight;                                                    // Eq. 3
    }
    res.paper_matrix = sum / wsum;  // Eq. 2
    res.camera_T_platform = make_transform<Scalar>(project_to_rotation<Scalar>(res.paper_matrix.template block<3, 3>(0, 0)),
                                                   res.paper_matrix.template block<3, 1>(0, 3));
    finish_linear(res, w, /*use_tag_rotations=*/true);
  }

  void fuse_robust(Result& res, Work& w, const Transform3<Scalar>* prior) const noexcept {
    // 1. the hypothesis with the most support (area-weighted) among all candidates (and the prior)
    Quat<Scalar> best_q = Quat<Scalar>::Identity();
    Vec3<Scalar> best_t = Vec3<Scalar>::Zero();
    Scalar best_support = Scalar(-1);
    Scalar best_rms = Scalar(0);
    for (std::size_t i = 0; i < w.n; ++i) {
      const TagWork& ti = w.tag[i];
      if (!ti.valid) continue;
      for (std::size_t s = 0; s < 2; ++s) {
        const Quat<Scalar>& q = ti.cand[s].q;
        const Vec3<Scalar> t = ti.cand[s].camera_T_platform.translation();
        Scalar support = Scalar(0);
        for (std::size_t j = 0; j < w.n; ++j) {
          const TagWork& tj = w.tag[j];
          if (!tj.valid) continue;
          if (agree(q, t, tj.cand[0].q, tj.cand[0].camera_T_platform.translation()) ||
              agree(q, t, tj.cand[1].q, tj.cand[1].camera_T_platform.translation())) {
            support += tj.weight;
          }
        }
        Scalar rms = ti.planar.solutions[s].rms_px;
        if (prior != nullptr) {  // with a prior, closeness to it breaks ties instead of reprojection
          rms = Scalar(1) - std::abs(q.dot(Quat<Scalar>(prior->linear())));
        }
        const bool better = support > best_support * (Scalar(1) + Scalar(1e-9)) ||
                            (support >= best_support * (Scalar(1) - Scalar(1e-9)) && rms < best_rms);
        if (better) {
          best_support = support;
          best_rms = rms;
          best_q = q;
          best_t = t;
        }
      }
    }
    // 2. each tag's solution nearest the hypothesis; tags agreeing with none are dropped
    select_inliers(w, best_q, best_t);
    Mat3<Scalar> R = Mat3<Scalar>::Identity();
    Vec3<Scalar> t = Vec3<Scalar>::Zero();
    if (!consensus_mean(w, R, t)) {
      res.status = Status::InconsistentPose;
      mark_reports(res, w);
      return;
    }
    // 3. once more against the mean: re-admit tags that agree with it, drop those that do not
    select_inliers(w, Quat<Scalar>(R), t);
    if (!consensus_mean(w, R, t)) {
      res.status = Status::InconsistentPose;
      mark_reports(res, w);
      return;
    }
    res.camera_T_platform = make_transform<Scalar>(R, t);
    // A lone tag: ambiguous unless its solutions differ clearly or a prior decided.
    int n_in = 0;
    const TagWork* lone = nullptr;
    for (std::size_t i = 0; i < w.n; ++i) {
      if (w.tag[i].inlier) {
        ++n_in;
        lone = &w.tag[i];
      }
    }
    res.ambiguous = n_in == 1 && prior == nullptr && lone->planar.ambiguity_ratio() < params_.ambiguity_ratio;
    finish_linear(res, w, /*use_tag_rotations=*/false);
  }

  void select_inliers(Work& w, const Quat<Scalar>& q, const Vec3<Scalar>& t) const noexcept {
    for (std::size_t i = 0; i < w.n; ++i) {
      TagWork& tw = w.tag[i];
      tw.inlier = false;
      if (!tw.valid) continue;
      Scalar best = Scalar(-1);
      for (int s = 0; s < 2; ++s) {
        const Candidate& c = tw.cand[static_cast<std::size_t>(s)];
        if (!agree(q, t, c.q, c.camera_T_platform.translation())) continue;
        const Scalar closeness = std::abs(q.dot(c.q));
        if (closeness > best) {
          best = closeness;
          tw.chosen = s;
          tw.inlier = true;
        }
      }
    }
  }

  // Weighted chordal mean of the inliers' rotations, then the translation.
  bool consensus_mean(const Work& w, Mat3<Scalar>& R, Vec3<Scalar>& t) const noexcept {
    ChordalMean<Scalar> mean;
    for (std::size_t i = 0; i < w.n; ++i) {
      const TagWork& tw = w.tag[i];
      if (tw.inlier) mean.add(tw.cand[static_cast<std::size_t>(tw.chosen)].camera_T_platform.linear(), tw.weight);
    }
    if (!(mean.total_weight() > Scalar(0))) return false;
    R = mean.mean();
    // Translation given the consensus rotation: linear least squares on the
    // projection equations of every used corner (the per-tag translation step
    // of planar_pose.hpp over the whole pad). It uses the pad's full extent in
    // the image for depth, where an average of per-tag centres only has each
    // tag's own size: measured over 150 views at 6 m, median 0.044 m against
    // 0.082 m for the average of centres (PaperLinear: 0.076 m).
    Mat3<Scalar> AtA = Mat3<Scalar>::Zero();
    Vec3<Scalar> Atb = Vec3<Scalar>::Zero();
    for (std::size_t i = 0; i < w.n; ++i) {
      const TagWork& tw = w.tag[i];
      if (!tw.inlier) continue;
      const auto& spec = layout_[static_cast<std::size_t>(tw.layout_index)];
      for (int c = 0; c < 4; ++c) {
        const Vec2<Scalar> x = camera_.normalize(w.obs[i].corners_px[static_cast<std::size_t>(c)]);
        Eigen::Matrix<Scalar, 2, 3> A;
        A << Scalar(1), Scalar(0), -x.x(), Scalar(0), Scalar(1), -x.y();
        const Vec3<Scalar> RX = R * (spec.platform_T_tag * tag_corner<Scalar>(c, spec.size_m));
        AtA.noalias() += A.transpose() * A;
        Atb.noalias() -= A.transpose() * (A * RX);
      }
    }
    t = AtA.ldlt().solve(Atb);
    return R.allFinite() && t.allFinite();
  }

  // Marks reports from the work state (Ok for inliers, InconsistentPose for valid non-inliers).
  static void mark_reports(Result& res, const Work& w) noexcept {
    res.n_used = 0;
    for (std::size_t i = 0; i < w.n; ++i) {
      const TagWork& tw = w.tag[i];
      if (!tw.valid) continue;
      res.tags[i].status = tw.inlier ? Status::Ok : Status::InconsistentPose;
      res.tags[i].solution = tw.inlier && w.planar ? tw.chosen : -1;
      if (tw.inlier) ++res.n_used;
    }
  }

  // Covariance and reprojection statistics for the linear methods: the
  // Cramér–Rao-like sigma^2 (J^T J)^-1 at the fused pose plus the scatter of
  // the per-tag estimates around it (which a linear mean does not remove).
  void finish_linear(Result& res, const Work& w, bool use_tag_rotations) const noexcept {
    mark_reports(res, w);
    const Mat3<Scalar> R = res.camera_T_platform.linear();
    const Vec3<Scalar> t = res.camera_T_platform.translation();
    Mat3<Scalar> St = Mat3<Scalar>::Zero(), Sr = Mat3<Scalar>::Zero();
    Scalar wsum = Scalar(0), w2sum = Scalar(0);
    for (std::size_t i = 0; i < w.n; ++i) {
      const TagWork& tw = w.tag[i];
      if (!tw.inlier) continue;
      const Candidate& c = tw.cand[static_cast<std::size_t>(tw.chosen)];
      Vec3<Scalar> ti = c.camera_T_platform.translation();
      if (!use_tag_rotations) {
        const auto& spec = layout_[static_cast<std::size_t>(tw.layout_index)];
        ti = tw.planar.solutions[static_cast<std::size_t>(tw.chosen)].camera_T_tag.translation() -
             R * spec.platform_T_tag.translation();
      }
      const Vec3<Scalar> dt = ti - t;
      const Vec3<Scalar> dr = so3_log<Scalar>(Mat3<Scalar>(c.camera_T_platform.linear() * R.transpose()));
      St.noalias() += tw.weight * dt * dt.transpose();
      Sr.noalias() += tw.weight * dr * dr.transpose();
      wsum += tw.weight;
      w2sum += tw.weight * tw.weight;
    }
    Mat6<Scalar> spread = Mat6<Scalar>::Zero();
    if (res.n_used > 1) {
      // variance of a weighted mean: (sum w_i^2 / (sum w_i)^2) * weighted variance, unbiased by n / (n - 1)
      const Scalar k = w2sum / (wsum * wsum) / wsum * Scalar(res.n_used) / Scalar(res.n_used - 1);
      spread.template topLeftCorner<3, 3>() = k * St;
      spread.template bottomRightCorner<3, 3>() = k * Sr;
    }
    Mat6<Scalar> H;
    Scalar sum_sq;
    int n_corners;
    evaluate(res, w, H, sum_sq, n_corners);
    res.covariance = params_.corner_sigma_px * params_.corner_sigma_px * regularised_inverse(H) + spread;
  }

  // At the result's pose: per-tag reprojection RMS of every valid tag, the
  // overall RMS of the used ones, and J^T J over the used corners.
  void evaluate(Result& res, const Work& w, Mat6<Scalar>& H, Scalar& sum_sq, int& n_corners) const noexcept {
    H.setZero();
    sum_sq = Scalar(0);
    n_corners = 0;
    const Mat3<Scalar> R = res.camera_T_platform.linear();
    const Vec3<Scalar> t = res.camera_T_platform.translation();
    for (std::size_t i = 0; i < w.n; ++i) {
      const TagWork& tw = w.tag[i];
      if (!tw.valid) continue;
      const auto& spec = layout_[static_cast<std::size_t>(tw.layout_index)];
      Scalar tag_ss = Scalar(0);
      bool in_front = true;
      for (int c = 0; c < 4; ++c) {
        const Vec3<Scalar> RX = R * (spec.platform_T_tag * tag_corner<Scalar>(c, spec.size_m));
        const Vec3<Scalar> P = RX + t;
        if (!(P.z() > Scalar(1e-6))) {
          in_front = false;
          break;
        }
        const Scalar iz = Scalar(1) / P.z();
        tag_ss += (camera_.project(P) - w.obs[i].corners_px[static_cast<std::size_t>(c)]).squaredNorm();
        if (!tw.inlier) continue;
        Eigen::Matrix<Scalar, 2, 3> dudP;
        dudP << camera_.fx * iz, Scalar(0), -camera_.fx * P.x() * iz * iz,  //
            Scalar(0), camera_.fy * iz, -camera_.fy * P.y() * iz * iz;
        Eigen::Matrix<Scalar, 2, 6> J;
        J.template leftCols<3>() = dudP;
        J.template rightCols<3>().noalias() = -dudP * skew<Scalar>(RX);
        H.noalias() += J.transpose() * J;
      }
      res.tags[i].rms_px = in_front ? std::sqrt(tag_ss / Scalar(8)) : std::numeric_limits<Scalar>::infinity();
      if (tw.inlier && in_front) {
        sum_sq += tag_ss;
        n_corners += 4;
      }
    }
    res.reproj_rms_px = n_corners > 0 ? std::sqrt(sum_sq / Scalar(2 * n_corners)) : Scalar(0);
  }

  static Mat6<Scalar> regularised_inverse(const Mat6<Scalar>& H) noexcept {
    // A tiny Tikhonov term keeps a rank-deficient H (one far tag) finite; its
    // poorly observed directions then get a very large, honest variance.
    const Scalar eps = Scalar(1e-9) * (H.diagonal().maxCoeff() + Scalar(1));
    Mat6<Scalar> A = H;
    A.diagonal().array() += eps;
    const Eigen::LDLT<Mat6<Scalar>> ldlt(A);
    Mat6<Scalar> inv = ldlt.solve(Mat6<Scalar>::Identity());
    symmetrize(inv);
    return inv.allFinite() ? inv : Mat6<Scalar>(Mat6<Scalar>::Identity() * Scalar(1e6));
  }

  // Joint's LM settings (both paths).
  RefineParams<Scalar> joint_refine_params() const noexcept {
    RefineParams<Scalar> rp;
    rp.max_iterations = params_.joint_max_iterations;
    rp.huber_px = params_.joint_huber_px;
    rp.cost_tolerance = params_.joint_cost_tolerance;
    return rp;
  }

  // Levenberg–Marquardt over every corner of every used tag, seeded by Robust;
  // tags are re-selected by their reprojection at the joint pose.
  void fuse_joint(Result& res, Work& w) const noexcept {
    std::array<Vec3<Scalar>, 4 * MaxTags> X;
    std::array<Vec2<Scalar>, 4 * MaxTags> u;
    const RefineParams<Scalar> rp = joint_refine_params();
    Transform3<Scalar> T = res.camera_T_platform;
    int iterations = 0;
    bool refined = false;
    constexpr int kPasses = 4;  // refine, re-select, ...; the last pass only refines
    for (int pass = 0; pass < kPasses; ++pass) {
      const std::size_t n = gather_corners(w, X, u);
      Transform3<Scalar> T_try = T;
      const RefineResult<Scalar> rr = refine_pose<Scalar>(camera_, X.data(), u.data(), static_cast<int>(n), T_try, rp);
      iterations += rr.iterations;
      if (rr.status != Status::Ok && rr.status != Status::NotConverged) break;  // keep the last good pose
      T = T_try;
      refined = true;
      if (pass == kPasses - 1) break;
      // re-select: every valid tag whose corners fit the joint pose is used
      bool changed = false;
      int n_in = 0;
      const Quat<Scalar> qT(T.linear());
      for (std::size_t i = 0; i < w.n; ++i) {
        TagWork& tw = w.tag[i];
        if (!tw.valid) continue;
        const bool in = tag_rms(tw, w.obs[i], T) < params_.joint_reject_rms_px;
        if (in != tw.inlier) {
          changed = true;
          tw.inlier = in;
          tw.chosen = std::abs(tw.cand[0].q.dot(qT)) >= std::abs(tw.cand[1].q.dot(qT)) ? 0 : 1;
        }
        n_in += in ? 1 : 0;
      }
      if (n_in == 0) {
        res.status = Status::InconsistentPose;
        mark_reports(res, w);
        return;
      }
      if (!changed) break;
    }
    if (!refined) res.method = FusionMethod::Robust;  // the joint solve failed: say what was delivered
    res.camera_T_platform = T;
    res.iterations = iterations;
    res.seed = refined ? JointSeed::Consensus : JointSeed::None;
    finish_joint(res, w);
  }

  // The direct path: the LM over every valid tag's corners from the prior, or without one (and
  // with two or more tags) from the largest tag's planar poses, best first. True (and res filled)
  // when a seed's LM ends at a pose every valid tag fits.
  bool fuse_joint_direct(Result& res, Work& w, const Transform3<Scalar>* prior) const noexcept {
    // A lone tag: the consensus path decides between its two planar poses (by the prior's
    // rotation, or flags it ambiguous); an LM from the prior would take the nearer minimum.
    if (w.n_valid < 2) return false;
    std::array<Vec3<Scalar>, 4 * MaxTags> X;
    std::array<Vec2<Scalar>, 4 * MaxTags> u;
    const std::size_t n = gather_corners(w, X, u);
    if (prior != nullptr) return joint_from_seed(res, w, X, u, n, *prior, JointSeed::Prior);
    std::size_t big = w.n;
    for (std::size_t i = 0; i < w.n; ++i) {
      if (w.tag[i].valid && (big == w.n || w.tag[i].weight > w.tag[big].weight)) big = i;
    }
    const TagWork& tb = w.tag[big];
    const auto& spec = layout_[static_cast<std::size_t>(tb.layout_index)];
    const Transform3<Scalar>& tag_T_platform = layout_.tag_T_platform(static_cast<std::size_t>(tb.layout_index));
    PlanarPoseParams<Scalar> pp = params_.planar;
    pp.refine = false;
    const PlanarPoseResult<Scalar> planar = solve_planar_pose<Scalar>(w.obs[big].corners_px, spec.size_m, camera_, pp);
    if (planar.status != Status::Ok) return false;
    for (const auto& sol : planar.solutions) {
      if (joint_from_seed(res, w, X, u, n, pad_pose_from_tag_eq1(sol.camera_T_tag, tag_T_platform),
                          JointSeed::LargestTag))
        return true;
    }
    return false;
  }

  bool joint_from_seed(Result& res, const Work& w, const std::array<Vec3<Scalar>, 4 * MaxTags>& X,
                       const std::array<Vec2<Scalar>, 4 * MaxTags>& u, std::size_t n, const Transform3<Scalar>& seed,
                       JointSeed kind) const noexcept {
    Transform3<Scalar> T = seed;
    const RefineResult<Scalar> rr =
        refine_pose<Scalar>(camera_, X.data(), u.data(), static_cast<int>(n), T, joint_refine_params());
    res.iterations += rr.iterations;
    if (rr.status != Status::Ok && rr.status != Status::NotConverged) return false;  // as the consensus path
    std::array<Scalar, MaxTags> rms{};
    Scalar sum_sq = Scalar(0);
    for (std::size_t i = 0; i < w.n; ++i) {
      if (!w.tag[i].valid) continue;
      rms[i] = tag_rms(w.tag[i], w.obs[i], T);
      if (!(rms[i] < params_.joint_reject_rms_px)) return false;
      sum_sq += Scalar(8) * rms[i] * rms[i];
    }
    res.camera_T_platform = T;
    res.seed = kind;
    if (rr.n_downweighted > 0) {  // the LM's normal matrix is Huber-weighted: evaluate afresh
      finish_joint(res, w);
      return true;
    }
    // every tag is used and no corner was down-weighted: the LM's normal matrix is J^T J over the
    // used corners at the solution, and the fit check has the reprojection errors
    mark_reports(res, w);
    for (std::size_t i = 0; i < w.n; ++i) {
      if (w.tag[i].valid) res.tags[i].rms_px = rms[i];
    }
    res.reproj_rms_px = std::sqrt(sum_sq / Scalar(2 * n));
    joint_covariance(res, rr.normal_matrix, sum_sq, static_cast<int>(n));
    return true;
  }

  // Reports and covariance at the joint pose.
  void finish_joint(Result& res, const Work& w) const noexcept {
    mark_reports(res, w);
    Mat6<Scalar> H;
    Scalar sum_sq;
    int n_corners;
    evaluate(res, w, H, sum_sq, n_corners);
    joint_covariance(res, H, sum_sq, n_corners);
  }

  // sigma^2 (J^T J)^-1, sigma^2 the prior corner noise blended with the residual estimate (8
  // pseudo-observations of prior).
  void joint_covariance(Result& res, const Mat6<Scalar>& H, Scalar sum_sq, int n_corners) const noexcept {
    const int dof = 2 * n_corners - 6;
    const Scalar s0 = params_.corner_sigma_px * params_.corner_sigma_px;
    const Scalar sigma2 = dof > 0 ? (sum_sq + Scalar(8) * s0) / Scalar(dof + 8) : s0;
    res.covariance = sigma2 * regularised_inverse(H);
  }

  // Corner model points (platform frame) and pixels of the used tags.
  std::size_t gather_corners(const Work& w, std::array<Vec3<Scalar>, 4 * MaxTags>& X,
                             std::array<Vec2<Scalar>, 4 * MaxTags>& u) const noexcept {
    std::size_t n = 0;
    for (std::size_t i = 0; i < w.n; ++i) {
      const TagWork& tw = w.tag[i];
      if (!tw.inlier) continue;
      const auto& spec = layout_[static_cast<std::size_t>(tw.layout_index)];
      for (int c = 0; c < 4; ++c) {
        X[n] = spec.platform_T_tag * tag_corner<Scalar>(c, spec.size_m);
        u[n] = w.obs[i].corners_px[static_cast<std::size_t>(c)];
        ++n;
      }
    }
    return n;
  }

  // Reprojection RMS of one tag's corners at a pad pose (inf when behind the camera).
  Scalar tag_rms(const TagWork& tw, const Observation& o, const Transform3<Scalar>& camera_T_platform) const noexcept {
    const auto& spec = layout_[static_cast<std::size_t>(tw.layout_index)];
    Scalar ss = Scalar(0);
    for (int c = 0; c < 4; ++c) {
      const Vec3<Scalar> P = camera_T_platform * (spec.platform_T_tag * tag_corner<Scalar>(c, spec.size_m));
      if (!(P.z() > Scalar(1e-6))) return std::numeric_limits<Scalar>::infinity();
      ss += (camera_.project(P) - o.corners_px[static_cast<std::size_t>(c)]).squaredNorm();
    }
    return std::sqrt(ss / Scalar(8));
  }

  Layout layout_;
  PinholeCamera<Scalar> camera_;
  Params params_;
  Scalar cos_half_consensus_;  // cos(consensus_angle_rad / 2), for agree()
  Status config_status_ = Status::Ok;
};

}  // namespace deckland
