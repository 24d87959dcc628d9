// deckland/core/so3.hpp — the few Lie-group helpers deckland needs on SO(3).
//
// Rotation vectors are in radians. `so3_exp(w)` is the rotation by |w| about
// w/|w|; `so3_log` is its inverse on angles in [0, pi]. Both are accurate near
// zero (Taylor branches) and finite for every finite input.
#pragma once

#include <cmath>

#include <Eigen/SVD>

#include "deckland/core/types.hpp"

namespace deckland {

/// Skew-symmetric matrix: skew(a) * b == a.cross(b).
template <typename Scalar>
[[nodiscard]] inline Mat3<Scalar> skew(const Vec3<Scalar>& a) noexcept {
  Mat3<Scalar> S;
  S << Scalar(0), -a.z(), a.y(),  //
      a.z(), Scalar(0), -a.x(),   //
      -a.y(), a.x(), Scalar(0);
  return S;
}

/// Exponential map R = exp([w]x) (Rodrigues).
template <typename Scalar>
[[nodiscard]] inline Mat3<Scalar> so3_exp(const Vec3<Scalar>& w) noexcept {
  const Scalar theta2 = w.squaredNorm();
  const Mat3<Scalar> W = skew(w);
  Scalar a, b;  // R = I + a W + b W^2
  if (theta2 < Scalar(1e-8)) {
    a = Scalar(1) - theta2 / Scalar(6);
    b = Scalar(0.5) - theta2 / Scalar(24);
  } else {
    const Scalar theta = std::sqrt(theta2);
    a = std::sin(theta) / theta;
    b = (Scalar(1) - std::cos(theta)) / theta2;
  }
  return Mat3<Scalar>::Identity() + a * W + b * (W * W);
}

/// Logarithm map: the rotation vector w with exp([w]x) == R, |w| in [0, pi].
/// R must be a rotation; the result is finite for any finite R.
template <typename Scalar>
[[nodiscard]] inline Vec3<Scalar> so3_log(const Mat3<Scalar>& R) noexcept {
  // Quaternion route: robust at every angle, including pi.
  Quat<Scalar> q(R);
  q.normalize();
  if (q.w() < Scalar(0)) q.coeffs() = -q.coeffs();
  const Vec3<Scalar> v = q.vec();
  const Scalar s = v.norm();
  if (s < Scalar(1e-9)) return Scalar(2) * v;  // small angle: w ~ 2 v
  const Scalar theta = Scalar(2) * std::atan2(s, q.w());
  return (theta / s) * v;
}

/// Angle of a rotation in [0, pi] (rad).
template <typename Scalar>
[[nodiscard]] inline Scalar rotation_angle(const Mat3<Scalar>& R) noexcept {
  return so3_log(R).norm();
}

/// Angle between two rotations (rad): |log(A^T B)|.
template <typename Scalar>
[[nodiscard]] inline Scalar rotation_distance(const Mat3<Scalar>& A, const Mat3<Scalar>& B) noexcept {
  return rotation_angle<Scalar>(A.transpose() * B);
}

/// True when R is orthonormal with det +1 within `tol` (Frobenius of R^T R - I).
template <typename Scalar>
[[nodiscard]] inline bool is_rotation(const Mat3<Scalar>& R, Scalar tol = Scalar(1e-4)) noexcept {
  if (!R.allFinite()) return false;
  const Scalar ortho = (R.transpose() * R - Mat3<Scalar>::Identity()).norm();
  return ortho <= tol && std::abs(R.determinant() - Scalar(1)) <= tol;
}

/// Norm tolerance of is_unit_quaternion: a host's attitude quaternion off 1 by more is refused.
inline constexpr double kUnitQuaternionNormTolerance = 1e-2;

/// When q's norm is within kUnitQuaternionNormTolerance of 1 (so it normalises to the rotation the
/// host meant; a zero or garbage quaternion does not), normalises q in place and returns true; else
/// (a non-finite q too) leaves q as it is and returns false. The norm is computed once.
template <typename Scalar>
[[nodiscard]] inline bool normalize_unit_quaternion(Quat<Scalar>& q) noexcept {
  const Scalar n = q.norm();
  if (!(std::abs(n - Scalar(1)) <= Scalar(kUnitQuaternionNormTolerance))) return false;
  q.coeffs() /= n;
  return true;
}

/// True when normalize_unit_quaternion would accept q.
template <typename Scalar>
[[nodiscard]] inline bool is_unit_quaternion(const Quat<Scalar>& q) noexcept {
  Quat<Scalar> copy = q;  // (a const reference: Eigen's fixed-size vectorisable types are not passed by value)
  return normalize_unit_quaternion(copy);
}

/// Nearest rotation (Frobenius) to an arbitrary 3x3 matrix, via SVD with the
/// determinant fixed to +1. Used to project averaged rotation matrices back
/// onto SO(3) (the chordal L2 mean).
template <typename Scalar>
[[nodiscard]] inline Mat3<Scalar> project_to_rotation(const Mat3<Scalar>& M) noexcept {
  const Eigen::JacobiSVD<Mat3<Scalar>> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3<Scalar> D = Mat3<Scalar>::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < Scalar(0) ? Scalar(-1) : Scalar(1);
  return svd.matrixU() * D * svd.matrixV().transpose();
}

}  // namespace deckland
