// deckland/vision/planar_pose.hpp — both poses of one square tag from its four corners.
//
// A small planar target seen in perspective has two poses that explain its
// corners almost equally well (the planar ambiguity: the tag tilted toward or
// away from the camera). libapriltag's `estimate_tag_pose` returns one of
// them; deckland returns both, best first, so that the consensus of several
// tags (vision/pose_fusion.hpp) or a prior can pick the right one.
//
// Method: the homography of the tag plane from its 4 corners (exact for 4
// points), then IPPE (Collins & Bartoli, "Infinitesimal Plane-based Pose
// Estimation", IJCV 2014) for the two rotations in closed form, the
// translation of each by linear least squares, and optionally a
// Levenberg–Marquardt refinement of each on the pixel reprojection error.
//
// Frames: the result is `camera_T_tag` (optical camera frame; tag frame of
// core/frames.hpp, origin at the tag centre). Corners in deckland's pixel
// convention and corner order (vision/tag_observation.hpp).
#pragma once

#include <array>
#include <cmath>
#include <utility>

#include <Eigen/LU>

#include "deckland/core/so3.hpp"
#include "deckland/core/status.hpp"
#include "deckland/core/types.hpp"
#include "deckland/vision/camera_model.hpp"
#include "deckland/vision/pnp_refine.hpp"
#include "deckland/vision/tag_observation.hpp"

namespace deckland {

template <typename Scalar_ = double>
struct PlanarPoseParams {
  using Scalar = Scalar_;
  Scalar min_area_px2 = Scalar(4);  ///< smaller corner quadrilaterals are ZeroArea, px^2
  /// Smallest |sin| of the angle at any corner: below it the corners are
  /// collinear (DegenerateGeometry).
  Scalar min_corner_sine = Scalar(0.05);
  bool refine = true;               ///< LM-refine each IPPE solution on the 4 corners
  RefineParams<Scalar> refine_params{};
};

template <typename Scalar_ = double>
struct PlanarPoseSolution {
  using Scalar = Scalar_;
  Transform3<Scalar> camera_T_tag = Transform3<Scalar>::Identity();
  Scalar rms_px = Scalar(0);  ///< reprojection RMS of the 4 corners, px
};

template <typename Scalar_ = double>
struct PlanarPoseResult {
  using Scalar = Scalar_;
  Status status = Status::NotInitialized;
  /// Both solutions, lowest reprojection error first. Valid when status is Ok.
  std::array<PlanarPoseSolution<Scalar>, 2> solutions{};
  [[nodiscard]] bool ok() const noexcept { return status == Status::Ok; }
  /// rms of the second solution over the first's, each floored at 1e-3 px
  /// (no detector is that precise: two solutions that both fit to less are
  /// alike, ratio 1, however their round-off compares); near 1 = ambiguous.
  [[nodiscard]] Scalar ambiguity_ratio() const noexcept {
    constexpr Scalar kFloorPx = Scalar(1e-3);
    return std::max(solutions[1].rms_px, kFloorPx) / std::max(solutions[0].rms_px, kFloorPx);
  }
};

/// Checks the four corners: finite, convex, consistently ordered (facing the
/// camera: counter-clockwise as drawn), not collinear, with enough area.
/// Returns Ok, NonFinite, ZeroArea or DegenerateGeometry.
template <typename Scalar>
[[nodiscard]] inline Status check_corners(const std::array<Vec2<Scalar>, 4>& c,
                                          const PlanarPoseParams<Scalar>& p = {}) noexcept {
  for (const auto& q : c) {
    if (!q.allFinite()) return Status::NonFinite;
  }
  const Scalar area = signed_area_px<Scalar>(c);
  if (std::abs(area) < p.min_area_px2) return Status::ZeroArea;
  // Visual counter-clockwise with y down: every turn has a negative z cross product.
  for (int i = 0; i < 4; ++i) {
    const Vec2<Scalar> e0 = c[static_cast<std::size_t>((i + 1) & 3)] - c[static_cast<std::size_t>(i)];
    const Vec2<Scalar> e1 = c[static_cast<std::size_t>((i + 2) & 3)] - c[static_cast<std::size_t>((i + 1) & 3)];
    const Scalar cross = e0.x() * e1.y() - e0.y() * e1.x();
    const Scalar norms = e0.norm() * e1.norm();
    if (!(norms > Scalar(0)) || -cross < p.min_corner_sine * norms) return Status::DegenerateGeometry;
  }
  return Status::Ok;
}

/// Homography H (H(2,2) = 1) mapping the canonical square (u, v) in
/// {(-1,1), (1,1), (1,-1), (-1,-1)} (the corner order of tag_observation.hpp,
/// in units of half the tag edge) to the four points `x` (normalised image
/// coordinates). Returns false when the 8x8 system is singular.
template <typename Scalar>
[[nodiscard]] inline bool square_homography(const std::array<Vec2<Scalar>, 4>& x, Mat3<Scalar>& H) noexcept {
  constexpr Scalar su[4] = {-1, 1, 1, -1};
  constexpr Scalar sv[4] = {1, 1, -1, -1};
  Eigen::Matrix<Scalar, 8, 8> A;
  Eigen::Matrix<Scalar, 8, 1> b;
  for (int i = 0; i < 4; ++i) {
    const Scalar u = su[i], v = sv[i];
    const Scalar xi = x[static_cast<std::size_t>(i)].x(), yi = x[static_cast<std::size_t>(i)].y();
    A.row(2 * i) << u, v, Scalar(1), Scalar(0), Scalar(0), Scalar(0), -u * xi, -v * xi;
    A.row(2 * i + 1) << Scalar(0), Scalar(0), Scalar(0), u, v, Scalar(1), -u * yi, -v * yi;
    b(2 * i) = xi;
    b(2 * i + 1) = yi;
  }
  const Eigen::PartialPivLU<Eigen::Matrix<Scalar, 8, 8>> lu(A);
  if (!(std::abs(lu.determinant()) > Scalar(1e-14))) return false;
  const Eigen::Matrix<Scalar, 8, 1> h = lu.solve(b);
  if (!h.allFinite()) return false;
  H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), Scalar(1);
  return true;
}

/// IPPE: the two rotations camera_R_plane of a plane whose origin projects to
/// the normalised image point `v` and whose projection has Jacobian `J`
/// (d normalised image / d plane coordinates, at the origin). Also returns
/// gamma = 1 / depth of the origin. Collins & Bartoli 2014, Sec. 4.
template <typename Scalar>
inline void ippe_rotations(const Mat2<Scalar>& J, const Vec2<Scalar>& v, Mat3<Scalar>& R1, Mat3<Scalar>& R2) noexcept {
  // Rv: rotation taking the optical axis e_z onto the ray through v.
  const Vec3<Scalar> ray = Vec3<Scalar>(v.x(), v.y(), Scalar(1)).normalized();
  const Vec3<Scalar> k(-ray.y(), ray.x(), Scalar(0));  // e_z x ray
  const Mat3<Scalar> K = skew<Scalar>(k);
  const Mat3<Scalar> Rv = Mat3<Scalar>::Identity() + K + (K * K) / (Scalar(1) + ray.z());
  // B = [I | -v] * Rv(:, 0:2); then A = B^-1 J = gamma * (top-left 2x2 of the rotated-frame rotation).
  Mat2<Scalar> B;
  B << Rv(0, 0) - v.x() * Rv(2, 0), Rv(0, 1) - v.x() * Rv(2, 1),  //
      Rv(1, 0) - v.y() * Rv(2, 0), Rv(1, 1) - v.y() * Rv(2, 1);
  const Mat2<Scalar> A = B.inverse() * J;
  // gamma: largest singular value of A.
  const Mat2<Scalar> AtA = A.transpose() * A;
  const Scalar tr = AtA(0, 0) + AtA(1, 1);
  const Scalar dif = AtA(0, 0) - AtA(1, 1);
  const Scalar gamma = std::sqrt(Scalar(0.5) * (tr + std::sqrt(dif * dif + Scalar(4) * AtA(0, 1) * AtA(0, 1))));
  const Mat2<Scalar> M = A / gamma;  // top-left block of a rotation: columns have norm <= 1
  Scalar b0 = std::sqrt(std::max(Scalar(0), Scalar(1) - M(0, 0) * M(0, 0) - M(1, 0) * M(1, 0)));
  Scalar b1 = std::sqrt(std::max(Scalar(0), Scalar(1) - M(0, 1) * M(0, 1) - M(1, 1) * M(1, 1)));
  // Orthogonality of the two columns: M00 M01 + M10 M11 + b0 b1 = 0.
  if (M(0, 0) * M(0, 1) + M(1, 0) * M(1, 1) > Scalar(0)) b1 = -b1;
  for (int s = 0; s < 2; ++s) {
    const Scalar sign = s == 0 ? Scalar(1) : Scalar(-1);
    const Vec3<Scalar> c0(M(0, 0), M(1, 0), sign * b0);
    const Vec3<Scalar> c1(M(0, 1), M(1, 1), sign * b1);
    Mat3<Scalar> Rt;
    Rt.col(0) = c0;
    Rt.col(1) = c1;
    Rt.col(2) = c0.cross(c1);
    Mat3<Scalar>& out = s == 0 ? R1 : R2;
    out = Rv * project_to_rotation<Scalar>(Rt);
  }
}

/// Translation of a plane of known rotation from point correspondences
/// (linear least squares on the projection equations).
template <typename Scalar>
[[nodiscard]] inline Vec3<Scalar> plane_translation(const Mat3<Scalar>& R, const std::array<Vec3<Scalar>, 4>& X,
                                                    const std::array<Vec2<Scalar>, 4>& x) noexcept {
  Mat3<Scalar> AtA = Mat3<Scalar>::Zero();
  Vec3<Scalar> Atb = Vec3<Scalar>::Zero();
  for (std::size_t i = 0; i < 4; ++i) {
    Eigen::Matrix<Scalar, 2, 3> A;
    A << Scalar(1), Scalar(0), -x[i].x(), Scalar(0), Scalar(1), -x[i].y();
    const Vec2<Scalar> b = -(A * (R * X[i]));
    AtA.noalias() += A.transpose() * A;
    Atb.noalias() += A.transpose() * b;
  }
  return AtA.ldlt().solve(Atb);
}

/// Both poses of a square tag of edge `size_m` from its four corners.
/// Status: Ok, NonFinite, InvalidArgument (size or camera), ZeroArea,
/// DegenerateGeometry, BehindCamera. noexcept; allocates nothing.
template <typename Scalar>
[[nodiscard]] inline PlanarPoseResult<Scalar> solve_planar_pose(const std::array<Vec2<Scalar>, 4>& corners_px,
                                                                Scalar size_m, const PinholeCamera<Scalar>& cam,
                                                                const PlanarPoseParams<Scalar>& p = {}) noexcept {
  PlanarPoseResult<Scalar> res;
  if (!std::isfinite(size_m) || !(size_m > Scalar(0)) || !cam.valid()) {
    res.status = Status::InvalidArgument;
    return res;
  }
  res.status = check_corners<Scalar>(corners_px, p);
  if (res.status != Status::Ok) return res;

  std::array<Vec2<Scalar>, 4> xn;
  std::array<Vec3<Scalar>, 4> X;
  for (int i = 0; i < 4; ++i) {
    xn[static_cast<std::size_t>(i)] = cam.normalize(corners_px[static_cast<std::size_t>(i)]);
    X[static_cast<std::size_t>(i)] = tag_corner<Scalar>(i, size_m);
  }
  Mat3<Scalar> H;
  if (!square_homography<Scalar>(xn, H)) {
    res.status = Status::DegenerateGeometry;
    return res;
  }
  // Jacobian at the tag centre, per metre of tag plane (the square is in units of size/2).
  const Scalar per_m = Scalar(2) / size_m;
  Mat2<Scalar> J;
  J << (H(0, 0) - H(2, 0) * H(0, 2)) * per_m, (H(0, 1) - H(2, 1) * H(0, 2)) * per_m,  //
      (H(1, 0) - H(2, 0) * H(1, 2)) * per_m, (H(1, 1) - H(2, 1) * H(1, 2)) * per_m;
  const Vec2<Scalar> v(H(0, 2), H(1, 2));
  Mat3<Scalar> Rs[2];
  ippe_rotations<Scalar>(J, v, Rs[0], Rs[1]);
  // Plain reprojection RMS of a pose (px).
  const auto unrefined_rms = [&](const Transform3<Scalar>& T) noexcept {
    Scalar ss = Scalar(0);
    for (std::size_t i = 0; i < 4; ++i) ss += (cam.project(T * X[i]) - corners_px[i]).squaredNorm();
    return std::sqrt(ss / Scalar(8));
  };

  for (int s = 0; s < 2; ++s) {
    auto& sol = res.solutions[static_cast<std::size_t>(s)];
    const Vec3<Scalar> t = plane_translation<Scalar>(Rs[s], X, xn);
    if (!t.allFinite() || !Rs[s].allFinite()) {
      res.status = Status::NonFinite;
      return res;
    }
    if (!(t.z() > Scalar(0))) {
      res.status = Status::BehindCamera;
      return res;
    }
    sol.camera_T_tag = make_transform<Scalar>(Rs[s], t);
    if (p.refine) {
      Transform3<Scalar> refined = sol.camera_T_tag;
      const RefineResult<Scalar> rr = refine_pose<Scalar>(cam, X.data(), corners_px.data(), 4, refined, p.refine_params);
      if (rr.status == Status::Ok || rr.status == Status::NotConverged) {
        sol.camera_T_tag = refined;
        sol.rms_px = rr.rms_px;
      } else {
        sol.rms_px = unrefined_rms(sol.camera_T_tag);
      }
    } else {
      sol.rms_px = unrefined_rms(sol.camera_T_tag);
    }
    // Corners at extreme magnitudes (found by tests/fuzz) can round a solution off SO(3) or
    // overflow its RMS: such a tag has no usable pose.
    if (!sol.camera_T_tag.matrix().allFinite() || !is_rotation<Scalar>(sol.camera_T_tag.linear()) ||
        !std::isfinite(sol.rms_px)) {
      res.status = Status::DegenerateGeometry;
      return res;
    }
  }
  if (res.solutions[1].rms_px < res.solutions[0].rms_px) std::swap(res.solutions[0], res.solutions[1]);
  res.status = Status::Ok;
  return res;
}

}  // namespace deckland
