// deckland/vision/pnp_refine.hpp — Levenberg–Marquardt on pixel reprojection error.
//
// One routine serves both the per-tag planar pose (4 corners) and the joint
// refinement over all corners of all tags (the `Joint` fusion method): it
// refines `camera_T_model` so that the pinhole projection of the model points
// X_i (model frame, m) lands on the measured pixels u_i (deckland's pixel
// convention), optionally with Huber weights (robust to a bad corner).
//
// Parametrisation (also the order of the 6x6 normal matrix and of every
// covariance deckland reports for a pose): delta = [dt (m), dtheta (rad)],
// both in the camera frame, applied as
//   t <- t + dt,   R <- exp([dtheta]x) R.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "deckland/core/so3.hpp"
#include "deckland/core/status.hpp"
#include "deckland/core/types.hpp"
#include "deckland/vision/camera_model.hpp"

namespace deckland {

template <typename Scalar_ = double>
struct RefineParams {
  using Scalar = Scalar_;
  int max_iterations = 10;             ///< LM iterations (each one residual + Jacobian pass)
  Scalar huber_px = Scalar(0);         ///< Huber threshold on a corner's residual norm, px; 0 = plain least squares
  Scalar step_tolerance = Scalar(1e-9);  ///< stop when |delta| (m, rad) falls below this
  /// ... or when a step lowers the cost by at most this fraction of (1 + cost),
  /// or when the next Gauss–Newton step would (its Newton decrement g^T H^-1 g)
  Scalar cost_tolerance = Scalar(1e-12);
  Scalar initial_lambda = Scalar(1e-4);  ///< LM damping, relative to diag(H)
  Scalar min_depth_m = Scalar(1e-3);   ///< points closer to the image plane than this are "behind the camera"

  /// nullptr when every field is valid, else the name of the first bad one: max_iterations in
  /// [0, 1000] (0: no refinement), huber_px, step_tolerance and min_depth_m finite and >= 0,
  /// cost_tolerance in [0, 1), initial_lambda finite and > 0.
  [[nodiscard]] const char* validate() const noexcept {
    const auto nonneg = [](Scalar v) { return std::isfinite(v) && v >= Scalar(0); };
    if (max_iterations < 0 || max_iterations > 1000) return "max_iterations";
    if (!nonneg(huber_px)) return "huber_px";
    if (!nonneg(step_tolerance)) return "step_tolerance";
    if (!(nonneg(cost_tolerance) && cost_tolerance < Scalar(1))) return "cost_tolerance";
    if (!(std::isfinite(initial_lambda) && initial_lambda > Scalar(0))) return "initial_lambda";
    if (!nonneg(min_depth_m)) return "min_depth_m";
    return nullptr;
  }
};

template <typename Scalar_ = double>
struct RefineResult {
  using Scalar = Scalar_;
  Status status = Status::NotInitialized;  ///< Ok, BehindCamera, NonFinite, NotConverged, EmptyInput
  int iterations = 0;
  int evaluations = 0;  ///< passes over the points (residuals and normal equations)
  int attempts = 0;     ///< step attempts (accepted or not)
  int decrements = 0;   ///< Newton decrements computed (one 6x6 LDLT and solve each)
  Scalar rms_px = Scalar(0);  ///< RMS of the per-coordinate residuals at the solution, px
  Scalar cost = Scalar(0);    ///< sum of weighted squared residuals, px^2
  int n_downweighted = 0;     ///< points beyond huber_px at the solution (Huber weight < 1)
  /// J^T W J at the solution (px^-2 units per m or rad): sigma_px^2 * inverse
  /// is the pose covariance in the order [dt, dtheta].
  Mat6<Scalar> normal_matrix = Mat6<Scalar>::Zero();
};

namespace detail {

/// Residuals, normal matrix and gradient of the reprojection error at a pose.
/// Returns false when a point is behind the camera or a value is not finite.
template <typename Scalar>
[[nodiscard]] inline bool reprojection_normal_equations(const PinholeCamera<Scalar>& cam, const Vec3<Scalar>* X,
                                                        const Vec2<Scalar>* u, int n, const Mat3<Scalar>& R,
                                                        const Vec3<Scalar>& t, Scalar huber_px, Scalar min_depth,
                                                        Mat6<Scalar>& H, Vec6<Scalar>& g, Scalar& cost,
                                                        Scalar& sum_sq, int& n_down) noexcept {
  H.setZero();
  g.setZero();
  cost = Scalar(0);
  sum_sq = Scalar(0);
  n_down = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3<Scalar> RX = R * X[i];
    const Vec3<Scalar> P = RX + t;
    if (!(P.z() > min_depth)) return false;
    const Scalar iz = Scalar(1) / P.z();
    const Scalar xn = P.x() * iz, yn = P.y() * iz;
    const Vec2<Scalar> r(cam.fx * xn + cam.cx - u[i].x(), cam.fy * yn + cam.cy - u[i].y());
    const Scalar r2 = r.squaredNorm();
    Scalar w = Scalar(1);
    if (huber_px > Scalar(0) && r2 > huber_px * huber_px) {
      w = huber_px / std::sqrt(r2);
      ++n_down;
    }
    // d(pixel)/dP
    Eigen::Matrix<Scalar, 2, 3> dudP;
    dudP << cam.fx * iz, Scalar(0), -cam.fx * xn * iz,  //
        Scalar(0), cam.fy * iz, -cam.fy * yn * iz;
    // dP/d[dt, dtheta] = [I, -[RX]x]
    Eigen::Matrix<Scalar, 2, 6> J;
    J.template leftCols<3>() = dudP;
    J.template rightCols<3>().noalias() = -dudP * skew<Scalar>(RX);
    H.noalias() += w * J.transpose() * J;
    g.noalias() += w * J.transpose() * r;
    // Huber cost: quadratic inside, linear outside (consistent with the IRLS weight)
    cost += (w == Scalar(1)) ? r2 : huber_px * (Scalar(2) * std::sqrt(r2) - huber_px);
    sum_sq += r2;
  }
  return std::isfinite(cost) && H.allFinite() && g.allFinite();
}

}  // namespace detail

/// Refines `camera_T_model` in place by Levenberg–Marquardt on the pixel
/// reprojection error of `n` model points. Returns:
///   EmptyInput    n <= 0 or a null pointer
///   NonFinite     a NaN/Inf in the start pose, in a model point X_i or in a pixel u_i
///   BehindCamera  the start pose puts a (finite) model point closer than min_depth_m to the image plane
///   NotConverged  max_iterations used up (the pose is the best one found)
///   Ok            converged
/// The pose is left unchanged when the status is not Ok/NotConverged.
/// Allocates nothing; noexcept.
template <typename Scalar>
[[nodiscard]] inline RefineResult<Scalar> refine_pose(const PinholeCamera<Scalar>& cam, const Vec3<Scalar>* X,
                                                      const Vec2<Scalar>* u, int n,
                                                      Transform3<Scalar>& camera_T_model,
                                                      const RefineParams<Scalar>& p = {}) noexcept {
  RefineResult<Scalar> res;
  if (n <= 0 || X == nullptr || u == nullptr) {
    res.status = Status::EmptyInput;
    return res;
  }
  Mat3<Scalar> R = camera_T_model.linear();
  Vec3<Scalar> t = camera_T_model.translation();
  if (!R.allFinite() || !t.allFinite()) {
    res.status = Status::NonFinite;
    return res;
  }
  for (int i = 0; i < n; ++i) {  // a bad input is NonFinite, not "behind the camera"
    if (!X[i].allFinite() || !u[i].allFinite()) {
      res.status = Status::NonFinite;
      return res;
    }
  }
  Mat6<Scalar> H;
  Vec6<Scalar> g;
  Scalar cost, sum_sq;
  int n_down = 0;
  ++res.evaluations;
  if (!detail::reprojection_normal_equations(cam, X, u, n, R, t, p.huber_px, p.min_depth_m, H, g, cost, sum_sq,
                                             n_down)) {
    // false for a point behind the camera, or for finite inputs whose residuals overflow
    bool in_front = true;
    for (int i = 0; i < n; ++i) in_front = in_front && (R * X[i] + t).z() > p.min_depth_m;
    res.status = in_front ? Status::NonFinite : Status::BehindCamera;
    return res;
  }
  Scalar lambda = p.initial_lambda;
  bool converged = false;
  int it = 0;
  for (; it < p.max_iterations && !converged; ++it) {
    // Try steps with growing damping until the cost goes down (at most a few).
    bool accepted_step = false;
    for (int attempt = 0; attempt < 6 && !accepted_step; ++attempt) {
      ++res.attempts;
      Mat6<Scalar> A = H;
      A.diagonal() += lambda * (H.diagonal().array() + Scalar(1e-12)).matrix();
      const Eigen::LDLT<Mat6<Scalar>> ldlt(A);
      if (ldlt.info() != Eigen::Success) {
        lambda *= Scalar(10);
        continue;
      }
      const Vec6<Scalar> delta = -ldlt.solve(g);
      if (!delta.allFinite()) {
        lambda *= Scalar(10);
        continue;
      }
      const Mat3<Scalar> R_new = so3_exp<Scalar>(delta.template tail<3>()) * R;
      const Vec3<Scalar> t_new = t + delta.template head<3>();
      Mat6<Scalar> H_new;
      Vec6<Scalar> g_new;
      Scalar cost_new, sum_sq_new;
      int n_down_new = 0;
      ++res.evaluations;
      const bool ok = detail::reprojection_normal_equations(cam, X, u, n, R_new, t_new, p.huber_px, p.min_depth_m,
                                                            H_new, g_new, cost_new, sum_sq_new, n_down_new);
      if (ok && cost_new <= cost) {
        R = R_new;
        t = t_new;
        H = H_new;
        g = g_new;
        converged = delta.norm() < p.step_tolerance || (cost - cost_new) <= p.cost_tolerance * (Scalar(1) + cost);
        if (!converged && it + 1 < p.max_iterations) {
          // the decrease the next Gauss–Newton step would bring: when negligible, do not take it
          ++res.decrements;
          const Eigen::LDLT<Mat6<Scalar>> l(H);
          const Scalar decrement = g.dot(l.solve(g));
          converged = l.info() == Eigen::Success && std::isfinite(decrement) && decrement >= Scalar(0) &&
                      decrement <= p.cost_tolerance * (Scalar(1) + cost_new);
        }
        cost = cost_new;
        sum_sq = sum_sq_new;
        n_down = n_down_new;
        lambda = std::max(lambda / Scalar(10), Scalar(1e-12));
        accepted_step = true;
      } else {
        lambda *= Scalar(10);
      }
    }
    if (!accepted_step) converged = true;  // no step lowers the cost: at a minimum (to precision)
  }
  // Re-orthonormalise against accumulated round-off.
  camera_T_model.linear() = Quat<Scalar>(R).normalized().toRotationMatrix();
  camera_T_model.translation() = t;
  res.iterations = it;
  res.cost = cost;
  res.rms_px = std::sqrt(sum_sq / Scalar(2 * n));
  res.normal_matrix = H;
  res.n_downweighted = n_down;
  res.status = converged ? Status::Ok : Status::NotConverged;
  return res;
}

}  // namespace deckland
