// deckland/vision/pad_in_world.hpp — the pad in the world frame (the paper's Fig. 3).
//
// From the pad pose seen by the camera (camera_T_platform), the camera's
// mounting (body_T_camera) and the vehicle state at the image's exposure
// time, the vehicle-to-pad error in NED — the paper's e_p = p_l - p_q
// (Sec. 3.2) horizontal and vertical — the pad's absolute position and
// attitude in the world, and its yaw. Then, for a measurement that is
// `latency` old, the error carried to the present with the vehicle's own
// motion since the exposure and the pad's estimated velocity.
#pragma once

#include <cmath>

#include "deckland/core/frames.hpp"
#include "deckland/core/so3.hpp"
#include "deckland/core/status.hpp"
#include "deckland/core/time.hpp"
#include "deckland/core/types.hpp"
#include "deckland/estimation/vehicle_history.hpp"

namespace deckland {

template <typename Scalar_ = double>
struct PadInWorld {
  using Scalar = Scalar_;
  TimeS t_exposure = 0.0;
  Vec3<Scalar> e_world_m = Vec3<Scalar>::Zero();      ///< pad centre - vehicle body origin, NED, at exposure
  Vec3<Scalar> p_pad_world_m = Vec3<Scalar>::Zero();  ///< pad centre, NED (vehicle position + e)
  Mat3<Scalar> world_R_platform = Mat3<Scalar>::Identity();
  Scalar pad_yaw_rad = Scalar(0);                     ///< heading of the platform x axis (bow), NED
  Mat3<Scalar> cov_e_world = Mat3<Scalar>::Identity();  ///< covariance of e (and of p_pad), NED, m^2
};

/// The paper's Fig. 3: world_T_platform = world_T_body(t_exp) * body_T_camera
/// * camera_T_platform. `cov_camera` is the fusion covariance ([dt, dtheta]
/// in the camera frame); its translation block, rotated into NED, is the
/// covariance of e. Returns NonFinite or InvalidRotation (a pose or extrinsic that is not a rotation,
/// an attitude quaternion that is not is_unit_quaternion, as VehicleHistory checks) on bad
/// input, else Ok.
template <typename Scalar>
[[nodiscard]] inline Status pad_in_world(const Transform3<Scalar>& camera_T_platform, const Mat6<Scalar>& cov_camera,
                                         const Transform3<Scalar>& body_T_camera,
                                         const VehicleState<Scalar>& at_exposure, PadInWorld<Scalar>& out) noexcept {
  if (!camera_T_platform.matrix().allFinite() || !body_T_camera.matrix().allFinite() || !cov_camera.allFinite() ||
      !at_exposure.p_world_m.allFinite() || !at_exposure.world_q_body.coeffs().allFinite()) {
    return Status::NonFinite;
  }
  Quat<Scalar> world_q_body = at_exposure.world_q_body;
  if (!is_rotation<Scalar>(camera_T_platform.linear(), Scalar(1e-3)) ||
      !is_rotation<Scalar>(body_T_camera.linear(), Scalar(1e-3)) || !normalize_unit_quaternion(world_q_body)) {
    return Status::InvalidRotation;
  }
  const Mat3<Scalar> world_R_body = world_q_body.toRotationMatrix();
  const Mat3<Scalar> world_R_camera = world_R_body * body_T_camera.linear();
  out.t_exposure = at_exposure.t;
  out.e_world_m = world_R_body * (body_T_camera * camera_T_platform.translation());
  out.p_pad_world_m = at_exposure.p_world_m + out.e_world_m;
  out.world_R_platform = world_R_camera * camera_T_platform.linear();
  out.pad_yaw_rad = yaw_from_rotation<Scalar>(out.world_R_platform);
  out.cov_e_world = world_R_camera * cov_camera.template topLeftCorner<3, 3>() * world_R_camera.transpose();
  return Status::Ok;
}

/// The error of a measurement taken at `m.t_exposure`, carried to the present:
/// e(now) = p_pad(t_exp) + v_pad * (now - t_exp) - p_vehicle(now).
template <typename Scalar>
[[nodiscard]] inline Vec3<Scalar> error_now(const PadInWorld<Scalar>& m, const Vec3<Scalar>& v_pad_world_mps,
                                            const VehicleState<Scalar>& now) noexcept {
  return m.p_pad_world_m + Scalar(now.t - m.t_exposure) * v_pad_world_mps - now.p_world_m;
}

}  // namespace deckland
