#include "deckland/sim/px4_position_controller.hpp"
#include "shared_constants.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "alloc_counter.hpp"
#include "deckland/sim/quadrotor.hpp"
#include "test_helpers.hpp"

namespace deckland::sim {
namespace {

using test::matrices_near;

using ::deckland::test_constants::kDeg;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDt = 0.01;  // 100 Hz, about PX4's mc_pos_control rate on the local position estimate

/// Controller + vehicle, the estimate being the truth.
struct Loop {
  Quadrotor quad;
  Px4PositionController ctrl;
  Px4PositionControllerOutput out;
  double t = 0.0;

  explicit Loop(const Vec3<double>& p0_ned) {
    QuadrotorState s;
    s.position_ned = p0_ned;
    s.thrust_n = quad.params().hover_thrust_n();
    EXPECT_EQ(quad.set_state(s), Status::Ok);
  }
  PositionControllerState estimate() const {
    PositionControllerState e;
    e.position_ned = quad.position_ned();
    e.velocity_ned = quad.velocity_ned();
    e.world_R_body = quad.world_R_body();
    return e;
  }
  /// Runs for `duration_s`; `sp(t)` gives the setpoint; `each(loop)` sees every tick.
  template <typename SetpointFn, typename EachFn>
  void run(double duration_s, SetpointFn sp, const Vec3<double>& wind_ned, EachFn each) {
    const int n = static_cast<int>(std::lround(duration_s / kDt));
    for (int i = 0; i < n; ++i) {
      out = ctrl.update(kDt, estimate(), sp(t));
      ASSERT_TRUE(out.command.world_R_body.allFinite());
      ASSERT_TRUE(std::isfinite(out.command.thrust_n));
      ASSERT_EQ(quad.step(kDt, out.command, wind_ned), Status::Ok);
      t += kDt;
      each(*this);
    }
  }
  template <typename SetpointFn>
  void run(double duration_s, SetpointFn sp, const Vec3<double>& wind_ned = Vec3<double>::Zero()) {
    run(duration_s, sp, wind_ned, [](const Loop&) {});
  }
};

PositionSetpoint position_sp(const Vec3<double>& p, double yaw = 0.0) {
  PositionSetpoint s;
  s.position_ned = p;
  s.yaw_rad = yaw;
  return s;
}

TEST(Px4PositionControllerParams, DefaultsArePx4sAndValidate) {
  const Px4PositionControllerParams p;
  EXPECT_EQ(p.validate(), nullptr);
  EXPECT_DOUBLE_EQ(p.xy_p, 0.95);
  EXPECT_DOUBLE_EQ(p.xy_vel_p_acc, 1.8);
  EXPECT_DOUBLE_EQ(p.xy_vel_i_acc, 0.4);
  EXPECT_DOUBLE_EQ(p.xy_vel_d_acc, 0.2);
  EXPECT_DOUBLE_EQ(p.z_p, 1.0);
  EXPECT_DOUBLE_EQ(p.z_vel_p_acc, 4.0);
  EXPECT_DOUBLE_EQ(p.z_vel_i_acc, 2.0);
  EXPECT_DOUBLE_EQ(p.tilt_max_rad, 45.0 * kDeg);
  EXPECT_DOUBLE_EQ(p.thr_hover, 0.5);
  // the normalised hover thrust matches the default vehicle
  EXPECT_NEAR(p.thr_hover * p.max_thrust_n, QuadrotorParams{}.hover_thrust_n(), 1e-12);
  Px4PositionControllerParams bad;
  bad.thr_min = 0.6;
  EXPECT_STREQ(bad.validate(), "thr_min");
  bad = {};
  bad.xy_vel_p_acc = 0.0;
  EXPECT_STREQ(bad.validate(), "xy_vel_p_acc");
  EXPECT_FALSE(Px4PositionController(bad).ok());
}

TEST(Px4PositionController, HelpersFollowPx4Geometry) {
  // level thrust, yaw 0 -> identity; yaw kept for any moderate tilt
  EXPECT_TRUE(matrices_near(Px4PositionController::attitude_from_thrust({0, 0, -0.5}, 0.0), Mat3<double>::Identity(), 1e-12));
  const Mat3<double> R = Px4PositionController::attitude_from_thrust({0.2, -0.1, -0.5}, 1.0);
  EXPECT_TRUE(is_rotation<double>(R, 1e-9));
  EXPECT_NEAR(yaw_from_rotation<double>(R), 1.0, 1e-9);
  EXPECT_TRUE(matrices_near(R.col(2), -Vec3<double>(0.2, -0.1, -0.5).normalized(), 1e-12));
  // v0 has priority over v1 in the horizontal speed limit
  const Vec2<double> v = Px4PositionController::constrain_xy({3, 0}, {0, 4}, 4.0);
  EXPECT_NEAR(v.norm(), 4.0, 1e-12);
  EXPECT_NEAR(v.x(), 3.0, 1e-12);
  EXPECT_TRUE(matrices_near(Px4PositionController::constrain_xy({6, 0}, {0, 4}, 4.0), Vec2<double>(4, 0), 1e-12));
  EXPECT_TRUE(matrices_near(Px4PositionController::constrain_xy({1, 0}, {0, 1}, 4.0), Vec2<double>(1, 1), 0));
  // tilt limiting keeps the direction of the tilt
  const Vec3<double> z = Px4PositionController::limit_tilt(Vec3<double>(1, 1, 0.1).normalized(), Vec3<double>::UnitZ(), 0.5);
  EXPECT_NEAR(std::acos(z.z()), 0.5, 1e-12);
  EXPECT_NEAR(z.x(), z.y(), 1e-12);
}

TEST(Px4PositionController, HoldsHoverWithLevelAttitudeAtHoverThrust) {
  Loop loop({0, 0, -10});
  loop.run(5.0, [](double) { return position_sp({0, 0, -10}); });
  EXPECT_TRUE(matrices_near(loop.quad.position_ned(), Vec3<double>(0, 0, -10), 1e-6));
  EXPECT_NEAR(loop.out.command.thrust_n, QuadrotorParams{}.hover_thrust_n(), 1e-6);
  EXPECT_EQ(loop.out.status, Status::Ok);
}

TEST(Px4PositionController, HorizontalFiveMetreStepSettlesWithoutLargeOvershoot) {
  // GIVEN a vehicle hovering at 10 m
  Loop loop({0, 0, -10});
  double max_north = 0.0, max_alt_err = 0.0, settle_t = -1.0, max_tilt = 0.0;
  // WHEN the setpoint jumps 5 m north
  loop.run(
      10.0, [](double) { return position_sp({5, 0, -10}); }, Vec3<double>::Zero(),
      [&](const Loop& l) {
        max_north = std::max(max_north, l.quad.position_ned().x());
        max_alt_err = std::max(max_alt_err, std::abs(l.quad.position_ned().z() + 10.0));
        max_tilt = std::max(max_tilt, l.quad.tilt_rad());
        if (std::abs(l.quad.position_ned().x() - 5.0) > 0.05) settle_t = -1.0;
        else if (settle_t < 0.0) settle_t = l.t;
      });
  std::printf("5 m step: overshoot %.3f m, settled within 5 cm at t = %.2f s, altitude error <= %.3f m, tilt <= %.1f deg\n",
              max_north - 5.0, settle_t, max_alt_err, max_tilt / kDeg);
  // THEN it settles within 5 cm in a few seconds, overshooting under 10 % (PX4's default
  // gains on a raw offboard step: the slow velocity-integrator mode gives ~8 %)
  EXPECT_LT(max_north - 5.0, 0.5);
  EXPECT_GT(settle_t, 0.0);
  EXPECT_LT(settle_t, 6.0);
  EXPECT_LT(max_alt_err, 0.2);
  EXPECT_LE(max_tilt, 45.0 * kDeg + 1e-6);
}

TEST(Px4PositionController, VerticalStepsRespectClimbAndDescentLimits) {
  // GIVEN a vehicle hovering at 30 m, WHEN asked 20 m down, THEN it descends at most 1.5 m/s
  Loop loop({0, 0, -30});
  double max_dn = 0.0, max_up = 0.0;
  auto track = [&](const Loop& l) {
    max_dn = std::max(max_dn, l.quad.velocity_ned().z());
    max_up = std::max(max_up, -l.quad.velocity_ned().z());
    EXPECT_LE(l.out.velocity_setpoint_ned.z(), 1.5 + 1e-12);
    EXPECT_GE(l.out.velocity_setpoint_ned.z(), -3.0 - 1e-12);
  };
  loop.run(20.0, [](double) { return position_sp({0, 0, -10}); }, Vec3<double>::Zero(), track);
  EXPECT_NEAR(loop.quad.position_ned().z(), -10.0, 0.05);
  // WHEN asked 20 m up, THEN it climbs at most 3 m/s
  loop.run(15.0, [](double) { return position_sp({0, 0, -30}); }, Vec3<double>::Zero(), track);
  EXPECT_NEAR(loop.quad.position_ned().z(), -30.0, 0.05);
  std::printf("vertical: max descent %.3f m/s (limit 1.5), max climb %.3f m/s (limit 3.0)\n", max_dn, max_up);
  // (the setpoints above never exceed the limits; the vehicle's velocity overshoots them by a few %)
  EXPECT_LE(max_dn, 1.5 * 1.08);
  EXPECT_GE(max_dn, 1.4);
  EXPECT_LE(max_up, 3.0 * 1.08);
  EXPECT_GE(max_up, 2.8);
}

TEST(Px4PositionController, HorizontalSpeedAndTiltStayWithinLimits) {
  // GIVEN a setpoint 100 m away
  Loop loop({0, 0, -20});
  double max_speed = 0.0, max_tilt_cmd = 0.0;
  loop.run(
      15.0, [](double) { return position_sp({80, 60, -20}); }, Vec3<double>::Zero(),
      [&](const Loop& l) {
        max_speed = std::max(max_speed, l.quad.velocity_ned().head<2>().norm());
        max_tilt_cmd = std::max(max_tilt_cmd, std::acos(std::clamp(l.out.command.world_R_body(2, 2), -1.0, 1.0)));
        EXPECT_LE(l.out.velocity_setpoint_ned.head<2>().norm(), 12.0 + 1e-9);
        EXPECT_LE(l.out.command.thrust_n, QuadrotorParams{}.max_thrust_n + 1e-9);
      });
  std::printf("100 m leg: max horizontal speed %.2f m/s (limit 12), max commanded tilt %.1f deg (limit 45)\n", max_speed,
              max_tilt_cmd / kDeg);
  // THEN it cruises near 12 m/s without exceeding it, and never asks for more than 45 deg
  EXPECT_LE(max_speed, 12.0 * 1.02);
  EXPECT_GE(max_speed, 11.0);
  EXPECT_LE(max_tilt_cmd, 45.0 * kDeg + 1e-9);
}

TEST(Px4PositionController, FeedForwardTracksAMovingSetpointWithSmallLag) {
  // GIVEN a setpoint moving north at 1 m/s (a drifting deck, say)
  auto moving = [](bool with_ff) {
    return [with_ff](double t) {
      PositionSetpoint s = position_sp({1.0 * t, 0, -10});
      if (with_ff) s.velocity_ff_ned = Vec3<double>(1.0, 0, 0);
      return s;
    };
  };
  // WHEN tracked with and without the velocity feed-forward for 20 s
  Loop ff({0, 0, -10});
  ff.run(20.0, moving(true));
  Loop no_ff({0, 0, -10});
  no_ff.run(20.0, moving(false));
  const double lag_ff = ff.t - ff.quad.position_ned().x();
  const double lag_no_ff = no_ff.t - no_ff.quad.position_ned().x();
  std::printf("1 m/s moving setpoint after 20 s: lag %.3f m with feed-forward, %.3f m without\n", lag_ff, lag_no_ff);
  // THEN the feed-forward removes the lag a pure P position loop leaves (v / K_p ~ 1 m)
  EXPECT_LT(std::abs(lag_ff), 0.05);
  EXPECT_GT(lag_no_ff, 0.8);
  EXPECT_NEAR(ff.quad.velocity_ned().x(), 1.0, 0.01);
}

TEST(Px4PositionController, AnAccelerationFedForwardIsFollowedOnlyWhenScaledForTheDTerm) {
  // GIVEN a setpoint swaying 0.2 m north with a 4 s period (0.49 m/s^2 of acceleration at its peak),
  // its velocity fed forward, and its acceleration fed forward as it is or times (1 + MPC_XY_VEL_D_ACC):
  // the velocity loop takes D times the vehicle's measured acceleration back off the set-point
  const double w = 2.0 * kPi<double> / 4.0, amp = 0.2;
  const double d = Px4PositionControllerParams{}.xy_vel_d_acc;
  ASSERT_NEAR(d, 0.2, 1e-12);  // PX4's default
  const auto sway = [&](double accel_scale) {
    return [=](double t) {
      PositionSetpoint s = position_sp({amp * std::sin(w * t), 0, -10});
      s.velocity_ff_ned = Vec3<double>(amp * w * std::cos(w * t), 0, 0);
      s.acceleration_ff_ned = Vec3<double>(-accel_scale * amp * w * w * std::sin(w * t), 0, 0);
      return s;
    };
  };
  // WHEN each is tracked for 20 s and the last 8 s (two periods, settled) are compared with it
  const auto rms_error = [&](double accel_scale) {
    Loop loop({0, 0, -10});
    double sq = 0.0;
    int n = 0;
    loop.run(20.0, sway(accel_scale), Vec3<double>::Zero(), [&](const Loop& l) {
      if (l.t < 12.0) return;
      const double e = l.quad.position_ned().x() - amp * std::sin(w * l.t);
      sq += e * e;
      ++n;
    });
    return std::sqrt(sq / n);
  };
  const double as_is = rms_error(1.0), scaled = rms_error(1.0 + d), none = rms_error(0.0);
  std::printf("0.2 m sway at 4 s: rms tracking error %.4f m with the acceleration times 1 + D, %.4f m as it is, "
              "%.4f m without it\n", scaled, as_is, none);
  // THEN as it is, the acceleration leaves a trailing error; times (1 + D) the vehicle follows the sway
  // to within the attitude loop's lag
  EXPECT_LT(as_is, 0.8 * none);
  EXPECT_LT(scaled, 0.5 * as_is);
  EXPECT_LT(scaled, 0.01);
}

TEST(Px4PositionController, IntegratorRejectsWind) {
  // GIVEN a vehicle holding position, WHEN a 5 m/s wind from the west sets in
  Loop loop({0, 0, -10});
  double max_dev = 0.0;
  loop.run(
      30.0, [](double) { return position_sp({0, 0, -10}); }, Vec3<double>(0, 5, 0),
      [&](const Loop& l) { max_dev = std::max(max_dev, l.quad.position_ned().head<2>().norm()); });
  const double final_err = loop.quad.position_ned().head<2>().norm();
  std::printf("5 m/s wind step: max deviation %.3f m, error after 30 s %.4f m, integrator %.3f m/s^2\n", max_dev,
              final_err, loop.ctrl.velocity_integral().y());
  // THEN it is pushed off briefly and the integrator brings it back
  EXPECT_LT(max_dev, 1.5);
  EXPECT_LT(final_err, 0.05);
  // the integrator holds the drag: k_h w / m = 0.4 * 5 / 1.4 m/s^2, against the wind
  EXPECT_NEAR(loop.ctrl.velocity_integral().y(), -0.4 * 5.0 / 1.4, 0.05);
}

TEST(Px4PositionController, NanAxesHoldVelocityZero) {
  // GIVEN a vehicle moving north at 2 m/s
  Loop loop({0, 0, -10});
  QuadrotorState s = loop.quad.state();
  s.velocity_ned = Vec3<double>(2, 0, 0);
  ASSERT_EQ(loop.quad.set_state(s), Status::Ok);
  // WHEN the setpoint gives nothing at all (every field NaN)
  double v_at_2s = 0.0;
  loop.run(
      10.0, [](double) { return PositionSetpoint{}; }, Vec3<double>::Zero(),
      [&](const Loop& l) {
        if (std::abs(l.t - 2.0) < 1e-9) v_at_2s = l.quad.velocity_ned().norm();
      });
  std::printf("velocity hold from 2 m/s: %.3f m/s after 2 s, %.3f m/s after 10 s\n", v_at_2s,
              loop.quad.velocity_ned().norm());
  // THEN every axis holds velocity zero: it stops (the integrator's slow mode decays over seconds)
  EXPECT_EQ(loop.out.velocity_hold_axes, 7u);
  EXPECT_EQ(loop.out.status, Status::Ok);
  EXPECT_LT(v_at_2s, 0.5);
  EXPECT_NEAR(loop.quad.velocity_ned().norm(), 0.0, 0.05);
  // a velocity-only setpoint (position NaN) is a velocity command
  PositionSetpoint v;
  v.velocity_ff_ned = Vec3<double>(0, 1, 0);
  loop.run(5.0, [&](double) { return v; });
  EXPECT_EQ(loop.out.velocity_hold_axes, 0u);
  EXPECT_NEAR(loop.quad.velocity_ned().y(), 1.0, 0.02);
}

TEST(Px4PositionController, InfiniteSetpointFallsBackToHoldingPosition) {
  // GIVEN a vehicle flying north at ~2 m/s toward a far setpoint
  Loop loop({0, 0, -10});
  PositionSetpoint v;
  v.velocity_ff_ned = Vec3<double>(2, 0, 0);
  v.position_ned = Vec3<double>(kNan, 0, -10);
  loop.run(3.0, [&](double) { return v; });
  const Vec3<double> at_fault = loop.quad.position_ned();
  // WHEN the setpoint turns to Inf for 10 s
  loop.run(10.0, [](double) { return position_sp({kInf, 0, -10}); });
  // THEN the command stays finite, the fault is flagged, and it holds where the fault began
  EXPECT_TRUE(loop.out.setpoint_rejected);
  EXPECT_EQ(loop.out.status, Status::NonFinite);
  EXPECT_LT((loop.quad.position_ned() - at_fault).norm(), 0.05);
  EXPECT_NEAR(loop.quad.velocity_ned().norm(), 0.0, 0.01);
  // and resumes normal control as soon as a valid setpoint returns
  loop.run(0.1, [](double) { return position_sp({0, 0, -10}); });
  EXPECT_FALSE(loop.out.setpoint_rejected);
  EXPECT_EQ(loop.out.status, Status::Ok);
  // an Inf yaw is rejected the same way
  PositionSetpoint y = position_sp({0, 0, -10});
  y.yaw_rad = kInf;
  loop.run(0.1, [&](double) { return y; });
  EXPECT_TRUE(loop.out.setpoint_rejected);
}

TEST(Px4PositionController, NonFiniteEstimateOrDtNeverGivesANonFiniteCommand) {
  Px4PositionController c;
  PositionControllerState e;
  e.position_ned = Vec3<double>(0, 0, -10);
  const PositionSetpoint sp = position_sp({1, 2, -10}, 0.5);
  // every field of the estimate NaN in turn, and all at once
  for (int field = 0; field < 4; ++field) {
    PositionControllerState b = e;
    if (field == 0) b.position_ned.x() = kNan;
    if (field == 1) b.velocity_ned.z() = kInf;
    if (field == 2) b.world_R_body(0, 1) = kNan;
    if (field == 3) {
      b.position_ned.setConstant(kNan);
      b.velocity_ned.setConstant(kNan);
      b.world_R_body.setConstant(kNan);
    }
    for (int i = 0; i < 5; ++i) {
      const auto out = c.update(kDt, b, sp);
      EXPECT_TRUE(out.command.world_R_body.allFinite()) << field;
      EXPECT_TRUE(is_rotation<double>(out.command.world_R_body, 1e-9)) << field;
      EXPECT_TRUE(std::isfinite(out.command.thrust_n)) << field;
      EXPECT_TRUE(out.state_invalid) << field;
      EXPECT_EQ(out.status, Status::NonFinite) << field;
    }
  }
  // a bad dt repeats the last command and integrates nothing
  const Vec3<double> integral = c.velocity_integral();
  for (const double dt : {0.0, -1.0, kNan, kInf, 10.0}) {
    const auto out = c.update(dt, e, sp);
    EXPECT_EQ(out.status, Status::InvalidArgument);
    EXPECT_TRUE(out.command.world_R_body.allFinite());
    EXPECT_TRUE(std::isfinite(out.command.thrust_n));
  }
  EXPECT_TRUE(matrices_near(c.velocity_integral(), integral, 0));
}

TEST(Px4PositionController, MotorsOffPassesThroughAndResetsTheIntegrators) {
  Loop loop({0, 0, -10});
  loop.run(5.0, [](double) { return position_sp({0, 0, -10}); }, Vec3<double>(0, 5, 0));
  ASSERT_GT(loop.ctrl.velocity_integral().norm(), 0.5);
  PositionSetpoint off = position_sp({0, 0, -10});
  off.motors_off = true;
  const auto out = loop.ctrl.update(kDt, loop.estimate(), off);
  EXPECT_TRUE(out.command.motors_off);
  EXPECT_EQ(out.command.thrust_n, 0.0);
  EXPECT_TRUE(matrices_near(loop.ctrl.velocity_integral(), Vec3<double>::Zero(), 0));
  // and the vehicle falls
  loop.run(0.5, [&](double) { return off; });
  EXPECT_GT(loop.quad.velocity_ned().z(), 2.0);
}

TEST(Px4PositionController, FollowsTheYawSetpoint) {
  Loop loop({0, 0, -10});
  loop.run(3.0, [](double) { return position_sp({0, 0, -10}, 2.0); });
  EXPECT_NEAR(yaw_from_rotation<double>(loop.quad.world_R_body()), 2.0, 1e-3);
  // NaN yaw keeps the current heading
  PositionSetpoint s = position_sp({0, 0, -10});
  s.yaw_rad = kNan;
  loop.run(3.0, [&](double) { return s; });
  EXPECT_NEAR(yaw_from_rotation<double>(loop.quad.world_R_body()), 2.0, 1e-3);
}

TEST(Px4PositionController, UpdateAllocatesNothing) {
  Px4PositionController c;
  PositionControllerState e;
  e.velocity_ned = Vec3<double>(1, 2, 3);
  const PositionSetpoint sp = position_sp({10, -4, -2}, 0.3);
  test::NoAllocScope guard;
  for (int i = 0; i < 100; ++i) static_cast<void>(c.update(kDt, e, sp));
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace deckland::sim
