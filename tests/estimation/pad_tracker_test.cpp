#include "deckland/estimation/pad_tracker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "alloc_counter.hpp"
#include "deckland/sim/random.hpp"
#include "deckland/sim/vessel.hpp"
#include "test_helpers.hpp"

namespace deckland {
namespace {

PadInWorld<double> measurement(double t, const Vec2<double>& p, double yaw, double sd) {
  PadInWorld<double> m;
  m.t_exposure = t;
  m.p_pad_world_m = Vec3<double>(p.x(), p.y(), 0.0);
  m.pad_yaw_rad = yaw;
  m.cov_e_world = Mat3<double>::Identity() * sd * sd;
  return m;
}

// A track of a pad at rest at (1, 1), heading 0, seen at 20 Hz with 1 cm noise for 2 s; t: the next stamp.
PadTracker<double> track_of_a_pad_at_rest(double& t) {
  PadTracker<double> tr;
  for (int i = 0; i < 40; ++i, t += 0.05) {
    if (!accepted(tr.update(measurement(t, Vec2<double>(1, 1), 0, 0.01)))) return PadTracker<double>{};
  }
  return tr;
}

TEST(PadTracker, EstimatesTheDriftVelocityOfTheVessel) {
  // GIVEN a calm-sea tuning and a pad drifting at 0.5 m/s east-north-east, yawing slowly,
  // measured at 20 Hz with 3 cm noise
  PadTrackerParams<double> calm;
  calm.accel_sd_mps2 = 0.1;
  calm.accel_tau_s = 2.0;
  PadTracker<double> tr(calm);
  sim::Rng rng(1);
  const Vec2<double> v(0.2, 0.46);
  Status first = Status::Ok;
  int rejected = 0;
  for (int i = 0; i < 400; ++i) {
    const double t = 0.05 * i;
    const double n0 = rng.normal(0, 0.03);
    const double n1 = rng.normal(0, 0.03);
    const Status s = tr.update(measurement(t, Vec2<double>(3.0, -1.0) + t * v + Vec2<double>(n0, n1), 0.3 + 0.02 * t, 0.03));
    if (i == 0) first = s;
    else rejected += s == Status::GateRejected ? 1 : 0;
  }
  EXPECT_EQ(first, Status::Reinitialized);
  EXPECT_LE(rejected, 4);  // a 99.9 % gate on 400 honest measurements (one 3.5-sigma draw here)
  // THEN after 20 s the velocity is known to a few cm/s, consistently with the filter's own covariance
  const double sd_vn = std::sqrt(tr.covariance()(2, 2)), sd_ve = std::sqrt(tr.covariance()(3, 3));
  EXPECT_LT(sd_vn, 0.08);
  EXPECT_NEAR(tr.velocity().x(), v.x(), 3 * sd_vn);
  EXPECT_NEAR(tr.velocity().y(), v.y(), 3 * sd_ve);
  EXPECT_NEAR(tr.yaw_rate(), 0.02, 0.01);
  // AND it extrapolates the pad to the present (0.15 s after the last exposure)
  const Vec2<double> p_now = tr.position_at(19.95 + 0.15);
  EXPECT_NEAR((p_now - (Vec2<double>(3.0, -1.0) + 20.1 * v)).norm(), 0.0, 0.03);
}

TEST(PadTracker, FollowsAPadRidingTheWavesOfSeaState3) {
  // GIVEN the default tuning and the pad of the simulated catamaran in sea state 3 (drift, yaw and the
  // waves' orbital motion), measured at 20 Hz with 1 cm noise
  const sim::VesselMotion vessel(sim::VesselParams{}, sim::Rng(3));
  sim::Rng rng(9);
  PadTracker<double> tr;
  double se_v = 0, sv = 0, nees = 0;
  int n = 0;
  for (int k = 0; k < 20 * 200; ++k) {
    const double t = 0.05 * k;
    const sim::VesselState s = vessel.state(t);
    const double n0 = rng.normal(0, 0.01);
    const double n1 = rng.normal(0, 0.01);
    const Vec3<double> p = s.world_T_platform.translation();
    static_cast<void>(tr.update(measurement(t, Vec2<double>(p.x() + n0, p.y() + n1), s.yaw_rad, 0.01)));
    if (t < 20) continue;
    const Vec2<double> ev = tr.velocity() - s.v_pad_world_mps.head<2>();
    se_v += ev.squaredNorm();
    sv += s.v_pad_world_mps.head<2>().squaredNorm();
    nees += ev.dot(tr.covariance().block<2, 2>(2, 2).inverse() * ev);
    ++n;
  }
  const double rmse = std::sqrt(se_v / n), signal = std::sqrt(sv / n);
  std::printf("sea state 3 pad: velocity rmse %.3f m/s of a %.3f m/s rms signal; velocity NEES %.2f (2 = consistent)\n",
              rmse, signal, nees / n);
  // THEN its velocity is known well enough to feed forward, and its covariance says how well
  EXPECT_LT(rmse, 0.12);
  EXPECT_LT(rmse, 0.3 * signal);
  EXPECT_GT(nees / n, 0.5);
  EXPECT_LT(nees / n, 6.0);
}

TEST(PadTracker, GatesAFalseDetectionAndReinitialisesIfThePadReallyMoved) {
  PadTracker<double> tr;
  for (int i = 0; i < 40; ++i) ASSERT_TRUE(accepted(tr.update(measurement(0.05 * i, Vec2<double>(1, 1), 0, 0.02))));
  // a false detection 2 m away is rejected
  EXPECT_EQ(tr.update(measurement(2.0, Vec2<double>(3, 1), 0, 0.02)), Status::GateRejected);
  EXPECT_NEAR(tr.position_at(2.0).x(), 1.0, 0.01);
  // but the 5th consecutive one re-initialises there (the pad really is there: a GNSS jump of the host, say)
  Status s = Status::Ok;
  for (int i = 1; i <= 4; ++i) s = tr.update(measurement(2.0 + 0.05 * i, Vec2<double>(3, 1), 0, 0.02));
  EXPECT_EQ(s, Status::Reinitialized);
  EXPECT_NEAR(tr.position_at(2.2).x(), 3.0, 1e-9);
}

// The true frame of a pad 2 m away, at (3, 1) heading 0, at t: the track restarts on it, exactly.
void expect_restart_on_the_true_frame(PadTracker<double>& tr, double t) {
  EXPECT_EQ(tr.update(measurement(t, Vec2<double>(3, 1), 0, 0.01)), Status::Reinitialized);
  EXPECT_NEAR(tr.position_at(t).x(), 3.0, 1e-9);
  EXPECT_NEAR(tr.position_at(t).y(), 1.0, 1e-9);
  EXPECT_NEAR(tr.yaw_at(t), 0.0, 1e-9);
}

TEST(PadTracker, APoseWithAWrongHeadingMovesNothingAndSeedsNoRestart) {
  // GIVEN a track of a pad at rest at (1, 1), heading 0, seen at 20 Hz
  double t = 0.0;
  PadTracker<double> tr = track_of_a_pad_at_rest(t);
  ASSERT_TRUE(tr.initialised());
  // WHEN a tag's corners come in the wrong order (its pose turned by 90 deg, the pad centre carried
  // 3.6 cm along the tag's lever arm: inside the position gate, which would take it with its heading right)
  const Vec2<double> flipped(1.03, 1.02);
  {
    PadTracker<double> right_heading = tr;
    ASSERT_EQ(right_heading.update(measurement(t, flipped, 0.0, 0.01)), Status::Ok);
    ASSERT_GT(right_heading.position_at(t).x(), 1.01) << "precondition: the position gate takes it";
  }
  EXPECT_EQ(tr.update(measurement(t, flipped, 1.57, 0.01)), Status::GateRejected);
  // THEN nothing moved, and the position's rejection run did not advance
  EXPECT_NEAR(tr.position_at(t).x(), 1.0, 0.003);
  EXPECT_NEAR(tr.position_at(t).y(), 1.0, 0.003);
  EXPECT_NEAR(tr.yaw_at(t), 0.0, 0.01);
  EXPECT_EQ(tr.consecutive_yaw_rejections(), 1);
  // WHEN the pad is then seen 2 m away four times (a jump of the host's estimate, say), a flipped frame
  // of it comes fifth and a true one sixth
  for (int i = 0; i < 4; ++i) ASSERT_EQ(tr.update(measurement(t += 0.05, Vec2<double>(3, 1), 0, 0.01)), Status::GateRejected);
  EXPECT_EQ(tr.update(measurement(t += 0.05, Vec2<double>(3.1, 1.1), 1.57, 0.01)), Status::GateRejected);
  // THEN the restart comes on the true one, not on the flipped one
  expect_restart_on_the_true_frame(tr, t += 0.05);
}

TEST(PadTracker, FlippedFramesAmongTheTrueOnesNeverSeedTheRestart) {
  // GIVEN a track of a pad at rest at (1, 1), heading 0
  double t = 0.0;
  PadTracker<double> tr = track_of_a_pad_at_rest(t);
  ASSERT_TRUE(tr.initialised());
  // WHEN the pad is seen 2 m away (a jump of the host's estimate), every true frame after a flipped one
  for (int i = 0; i < 4; ++i) {
    ASSERT_EQ(tr.update(measurement(t += 0.05, Vec2<double>(3.1, 1.1), 1.57, 0.01)), Status::GateRejected);
    ASSERT_EQ(tr.update(measurement(t += 0.05, Vec2<double>(3, 1), 0, 0.01)), Status::GateRejected);
    // (a heading the gate takes ends the run of heading refusals, whatever the position gate says)
    ASSERT_EQ(tr.consecutive_yaw_rejections(), 0);
  }
  // THEN a fifth flipped frame is refused, and the restart comes on the fifth true one
  EXPECT_EQ(tr.update(measurement(t += 0.05, Vec2<double>(3.1, 1.1), 1.57, 0.01)), Status::GateRejected);
  expect_restart_on_the_true_frame(tr, t += 0.05);
}

TEST(PadTracker, AWrongPoseTheNextOneContradictsIsRetracted) {
  // GIVEN a track of a pad at rest at (1, 1), seen at 20 Hz with 5 mm noise (a camera 0.3 m over it),
  // then 0.1 s without a frame
  PadTrackerParams<double> q;
  q.min_position_sd_m = 0.005;  // LandingParams' floor
  const auto at_rest = [&](double window_s, double& t) {
    PadTrackerParams<double> w = q;
    w.retract_window_s = window_s;
    PadTracker<double> tr(w);
    for (int i = 0; i < 40; ++i, t += 0.05) EXPECT_TRUE(accepted(tr.update(measurement(t, Vec2<double>(1, 1), 0, 0.005))));
    t += 0.1;
    return tr;
  };
  double t = 0.0, t_twin = 0.0, t_off = 0.0;
  PadTracker<double> tr = at_rest(q.retract_window_s, t);
  PadTracker<double> twin = at_rest(q.retract_window_s, t_twin);
  PadTracker<double> off = at_rest(0.0, t_off);
  ASSERT_EQ(q.retract_window_s, 0.15);
  // WHEN one pose 5 cm off comes (a planar-pose flip of a single tag): inside the gate after the gap
  const PadInWorld<double> wrong = measurement(t, Vec2<double>(1.05, 1), 0, 0.005);
  ASSERT_EQ(tr.update(wrong), Status::Ok);
  ASSERT_EQ(off.update(wrong), Status::Ok);
  ASSERT_GT(tr.velocity().x(), 0.25) << "precondition: the wrong pose turned the track's velocity";
  // THEN without the retraction the four true poses after it are refused while the track runs away
  for (int i = 1; i <= 4; ++i) EXPECT_EQ(off.update(measurement(t + 0.05 * i, Vec2<double>(1, 1), 0, 0.005)), Status::GateRejected);
  EXPECT_GT(off.position_at(t + 0.2).x(), 1.1);
  // AND with it the first true pose retracts the wrong one: the track is, to round-off, the twin's
  // that never saw it, and the next poses are fused
  EXPECT_EQ(tr.update(measurement(t + 0.05, Vec2<double>(1, 1), 0, 0.005)), Status::Ok);
  EXPECT_EQ(tr.retractions(), 1u);
  EXPECT_EQ(twin.update(measurement(t + 0.05, Vec2<double>(1, 1), 0, 0.005)), Status::Ok);
  EXPECT_LT((tr.position_at(t + 0.05) - twin.position_at(t + 0.05)).norm(), 1e-9);
  EXPECT_LT((tr.velocity() - twin.velocity()).norm(), 1e-9);
  // (its covariance was propagated over two steps, the twin's over one)
  EXPECT_LT((tr.covariance() - twin.covariance()).norm(), 1e-6 * twin.covariance().norm());
  for (int i = 2; i <= 4; ++i) EXPECT_EQ(tr.update(measurement(t + 0.05 * i, Vec2<double>(1, 1), 0, 0.005)), Status::Ok);
  EXPECT_NEAR(tr.position_at(t + 0.2).x(), 1.0, 0.002);
  EXPECT_EQ(tr.retractions(), 1u);
  // AND a true pose that comes only after the window (0.15 s) retracts nothing
  double t_late = 0.0;
  PadTracker<double> late = at_rest(q.retract_window_s, t_late);
  ASSERT_EQ(late.update(measurement(t_late, Vec2<double>(1.05, 1), 0, 0.005)), Status::Ok);
  EXPECT_EQ(late.update(measurement(t_late + 0.2, Vec2<double>(1, 1), 0, 0.005)), Status::GateRejected);
  EXPECT_EQ(late.retractions(), 0u);
}

TEST(PadTracker, RetractLastGoesBackToTheStateWithoutTheLastPosition) {
  // GIVEN two tracks of a pad at rest at (1, 1), seen at 20 Hz with 5 mm noise, then 0.1 s without a frame
  PadTrackerParams<double> q;
  q.min_position_sd_m = 0.005;
  double t = 0.0;
  PadTracker<double> tr(q), twin(q);
  EXPECT_EQ(tr.retract_last(), Status::NotInitialized) << "nothing fused yet";
  for (int i = 0; i < 40; ++i, t += 0.05) {
    ASSERT_TRUE(accepted(tr.update(measurement(t, Vec2<double>(1, 1), 0, 0.005))));
    ASSERT_TRUE(accepted(twin.update(measurement(t, Vec2<double>(1, 1), 0, 0.005))));
  }
  t += 0.1;
  // WHEN one of them fuses a pose 5 cm off, and is then told to retract it
  ASSERT_EQ(tr.update(measurement(t, Vec2<double>(1.05, 1), 0, 0.005)), Status::Ok);
  ASSERT_GT(tr.velocity().x(), 0.25);
  EXPECT_EQ(tr.retract_last(), Status::Ok);
  // THEN it is the twin that never saw the pose, propagated to the pose's stamp, and counts it
  EXPECT_EQ(tr.retractions(), 1u);
  EXPECT_LT((tr.position_at(t) - twin.position_at(t)).norm(), 1e-9);
  EXPECT_LT((tr.velocity_at(t) - twin.velocity_at(t)).norm(), 1e-9);
  EXPECT_EQ(tr.last_update_s(), t);
  // AND the next true pose finds both alike
  ASSERT_EQ(tr.update(measurement(t + 0.05, Vec2<double>(1, 1), 0, 0.005)), Status::Ok);
  ASSERT_EQ(twin.update(measurement(t + 0.05, Vec2<double>(1, 1), 0, 0.005)), Status::Ok);
  EXPECT_LT((tr.position_at(t + 0.05) - twin.position_at(t + 0.05)).norm(), 1e-9);
  EXPECT_LT((tr.velocity() - twin.velocity()).norm(), 1e-9);
  // AND a second retraction without a newer fused position, or with the window off, changes nothing
  ASSERT_EQ(tr.retract_last(), Status::Ok) << "the pose just fused is retractable";
  EXPECT_EQ(tr.retract_last(), Status::NotInitialized);
  EXPECT_EQ(tr.retractions(), 2u);
  // AND nor does one after a restart, or past the window (a refused spike 0.2 s after the last fused
  // position carried the track on)
  ASSERT_EQ(tr.update(measurement(t + 10.0, Vec2<double>(1, 1), 0, 0.005)), Status::Reinitialized);
  EXPECT_EQ(tr.retract_last(), Status::NotInitialized);
  ASSERT_EQ(tr.update(measurement(t + 10.05, Vec2<double>(1, 1), 0, 0.005)), Status::Ok);
  ASSERT_EQ(tr.update(measurement(t + 10.25, Vec2<double>(4, 1), 0, 0.005)), Status::GateRejected);
  EXPECT_EQ(tr.retract_last(), Status::NotInitialized);
  EXPECT_EQ(tr.retractions(), 2u);
  PadTrackerParams<double> w = q;
  w.retract_window_s = 0.0;
  PadTracker<double> off(w);
  ASSERT_TRUE(accepted(off.update(measurement(0.0, Vec2<double>(1, 1), 0, 0.005))));
  ASSERT_TRUE(accepted(off.update(measurement(0.05, Vec2<double>(1.05, 1), 0, 0.005))));
  const Vec2<double> before = off.position_at(0.05);
  EXPECT_EQ(off.retract_last(), Status::NotInitialized);
  EXPECT_EQ(off.position_at(0.05), before);
  EXPECT_EQ(off.retractions(), 0u);
}

TEST(PadTracker, AJumpOfHeadingAndPositionTogetherRestartsTheTrack) {
  // GIVEN a track of a pad at rest at (1, 1), heading 0
  double t = 0.0;
  PadTracker<double> tr = track_of_a_pad_at_rest(t);
  ASSERT_TRUE(tr.initialised());
  // WHEN heading and position jump together (the host's own yaw estimate jumped by 0.5 rad)
  const int n = tr.params().reinit_after;
  int frames = 0;
  Status s = Status::GateRejected;
  while (s != Status::Reinitialized && frames < 4 * n) {
    s = tr.update(measurement(t += 0.05, Vec2<double>(1.5, 0.3), 0.5, 0.01));
    ++frames;
  }
  // THEN the track restarts on them after 2 reinit_after - 1 frames (it cannot lock itself out)
  EXPECT_EQ(s, Status::Reinitialized);
  EXPECT_EQ(frames, 2 * n - 1);
  EXPECT_NEAR(tr.position_at(t).x(), 1.5, 1e-9);
  EXPECT_NEAR(tr.yaw_at(t), 0.5, 1e-9);
}

TEST(PadTracker, AYawRateFromOneWrongHeadingIsUndoneByTheHeadingsThatFollow) {
  // GIVEN a track whose last heading (0.45 rad off) came 1.45 s after the one before: its yaw sd
  // has grown enough for the gate to take it, and the kick leaves a yaw rate of ~0.3 rad/s
  // (deckland-sim --seed 102 --sea-state 0 --drift 0 --wind 0.59 --wind-dir -84.2: the pad track
  // yawed around for 290 s while every true heading was gated out, and the placement never held)
  PadTracker<double> tr;
  const Vec2<double> p(1, 1);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(accepted(tr.update(measurement(0.05 * i, p, -0.45, 0.02))));
  ASSERT_TRUE(accepted(tr.update(measurement(1.55, p, 0.0, 0.02))));
  ASSERT_GT(std::abs(tr.yaw_rate()), 0.1);
  // AND the next half second of headings (taken in a hard manoeuvre) happens to follow that rate
  double t = 1.55;
  for (int i = 0; i < 10; ++i) {
    t += 0.05;
    ASSERT_TRUE(accepted(tr.update(measurement(t, p, 0.3 * (t - 1.55), 0.02))));
  }
  ASSERT_GT(tr.yaw_rate(), 0.2);
  // WHEN the true heading, 0, then keeps arriving at 20 Hz for 3 s
  int worst_run = 0;
  for (int i = 0; i < 60; ++i) {
    t += 0.05;
    const Status s = tr.update(measurement(t, p, 0.0, 0.02));
    ASSERT_TRUE(accepted(s) || (s == Status::GateRejected && tr.consecutive_yaw_rejections() > 0)) << to_string(s);
    worst_run = std::max(worst_run, tr.consecutive_yaw_rejections());
  }
  // THEN the gate refused at most reinit_after - 1 in a row, and the track holds the heading, not turning
  EXPECT_LT(worst_run, tr.params().reinit_after);
  EXPECT_NEAR(tr.yaw_at(t), 0.0, 0.02);
  EXPECT_NEAR(tr.yaw_at(t + 1.0), 0.0, 0.05);
  EXPECT_LT(std::abs(tr.yaw_rate()), 0.05);
}

TEST(PadTracker, BadInputChangesNothing) {
  PadTracker<double> tr;
  ASSERT_EQ(tr.update(measurement(1.0, Vec2<double>(1, 1), 0, 0.02)), Status::Reinitialized);
  const PadTracker<double> before = tr;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(tr.update(measurement(nan, Vec2<double>(1, 1), 0, 0.02)), Status::TimeNonFinite);
  EXPECT_EQ(tr.update(measurement(1.1, Vec2<double>(nan, 1), 0, 0.02)), Status::NonFinite);
  EXPECT_EQ(tr.update(measurement(1.1, Vec2<double>(1, 1), nan, 0.02)), Status::NonFinite);
  // absurd magnitudes (the fuzzer's 3e267 m, a 1e227 m^2 variance) overflowed the filter: refused
  EXPECT_EQ(tr.update(measurement(1.1, Vec2<double>(3e267, 1), 0, 0.02)), Status::InvalidArgument);
  EXPECT_EQ(tr.update(measurement(1.1, Vec2<double>(1, 1), 0, 1e5)), Status::InvalidArgument);
  EXPECT_EQ(tr.update(measurement(0.9, Vec2<double>(1, 1), 0, 0.02)), Status::TimeOutOfOrder);
  EXPECT_EQ(tr.update(measurement(1.0, Vec2<double>(1, 1), 0, 0.02)), Status::TimeRepeated);
  // the track is exactly as before the bad inputs
  EXPECT_EQ(tr.last_update_s(), before.last_update_s());
  EXPECT_EQ(tr.position_at(1.0), before.position_at(1.0));
  EXPECT_EQ(tr.velocity(), before.velocity());
  EXPECT_EQ(tr.acceleration(), before.acceleration());
  EXPECT_EQ(tr.covariance(), before.covariance());
  EXPECT_EQ(tr.yaw_at(1.0), before.yaw_at(1.0));
  EXPECT_EQ(tr.consecutive_rejections(), before.consecutive_rejections());
  EXPECT_TRUE(tr.position_at(1.0).allFinite());
  EXPECT_TRUE(tr.position_at(nan).allFinite());
  EXPECT_TRUE(tr.position_at(1e9).allFinite());  // bounded extrapolation
  EXPECT_EQ(PadTrackerParams<double>{}.validate(), nullptr);
  PadTrackerParams<double> p;
  p.gate_nis = 0;
  EXPECT_STREQ(p.validate(), "gate_nis");
}

TEST(PadTracker, UpdateAllocatesNothing) {
  PadTracker<double> tr;
  test::NoAllocScope guard;
  for (int i = 0; i < 100; ++i) static_cast<void>(tr.update(measurement(0.05 * i, Vec2<double>(1, 1), 0.1, 0.02)));
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace deckland
