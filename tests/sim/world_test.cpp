// Closed-loop scenarios of issue 5: the world with the deckland controller.
#include "deckland/sim/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "deckland/sim/baseline_controller.hpp"
#include "test_helpers.hpp"

namespace deckland::sim {
namespace {

struct Flight {
  FlightResult result;
  std::vector<TickRecord> ticks;
};

Flight fly(const Scenario& sc, const LandingParams<double>& base = LandingParams<double>{}, bool keep_ticks = false) {
  LandingController<double> controller(reference_pad<double>(), host_params(sc, base));
  EXPECT_EQ(controller.config_status(), Status::Ok);
  World<LandingController<double>> world(sc, controller);
  Flight f;
  while (world.step()) {
    if (keep_ticks && world.control_tick()) f.ticks.push_back(world.last_record());
  }
  f.result = world.result();
  return f;
}

bool same_bits(const TickRecord& a, const TickRecord& b) {
  const auto eq = [](const Vec3<double>& x, const Vec3<double>& y) { return std::memcmp(x.data(), y.data(), sizeof(double) * 3) == 0; };
  return a.t_s == b.t_s && a.state == b.state && eq(a.uav_ned, b.uav_ned) && eq(a.sp_ned, b.sp_ned) &&
         eq(a.pad_ned, b.pad_ned) && eq(a.deck_rpy, b.deck_rpy) && a.tags_seen == b.tags_seen &&
         std::memcmp(&a.range_m, &b.range_m, sizeof(double)) == 0 &&
         std::memcmp(&a.rel_vz_est, &b.rel_vz_est, sizeof(double)) == 0 && a.rel_vz_true == b.rel_vz_true;
}

TEST(World, TheSameSeedFliesTheSameFlightBitForBit) {
  // GIVEN the paper's run (sea state 3, 0.21 m/s lateral drift) with seed 7
  Scenario sc;
  sc.seed = 7;
  sc.duration_s = 40.0;
  // WHEN flown twice
  const Flight a = fly(sc, LandingParams<double>{}, true);
  const Flight b = fly(sc, LandingParams<double>{}, true);
  // THEN every logged tick (the CSV rows) is identical, bit for bit
  ASSERT_EQ(a.ticks.size(), b.ticks.size());
  ASSERT_GT(a.ticks.size(), 100u);
  for (std::size_t i = 0; i < a.ticks.size(); ++i) ASSERT_TRUE(same_bits(a.ticks[i], b.ticks[i])) << "tick " << i;
  // AND another seed flies another flight
  sc.seed = 8;
  const Flight c = fly(sc, LandingParams<double>{}, true);
  bool differs = false;
  for (std::size_t i = 0; i < std::min(a.ticks.size(), c.ticks.size()) && !differs; ++i) {
    differs = !same_bits(a.ticks[i], c.ticks[i]);
  }
  EXPECT_TRUE(differs);
}

TEST(World, ACalmSeaLandingSucceedsSoftlyOnTheCentre) {
  // GIVEN a flat calm sea and a vessel holding position
  Scenario sc;
  sc.seed = 3;
  sc.hs_m = 0.0;
  sc.drift_mps = 0.0;
  // WHEN the deckland controller lands
  const Flight f = fly(sc);
  // THEN it lands on the pad, near its centre, softly
  EXPECT_EQ(f.result.outcome, Outcome::Landed) << to_string(f.result.outcome);
  EXPECT_LT(f.result.touchdown.offset_m, 0.15);
  EXPECT_LT(f.result.touchdown.rel_vz_mps, 0.5);
  EXPECT_GT(f.result.touchdown.rel_vz_mps, 0.0);
  EXPECT_EQ(f.result.retries, 0);
}

TEST(World, ThePapersRunLandsInAtLeast19Of20Seeds) {
  // GIVEN sea state 3 and the paper's 0.21 m/s lateral drift, the pad out of view at the rendezvous
  int landed = 0, unsafe = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    Scenario sc;
    sc.seed = seed;
    // WHEN each seed is flown by the deckland controller
    const Flight f = fly(sc);
    landed += f.result.outcome == Outcome::Landed ? 1 : 0;
    unsafe += (f.result.outcome == Outcome::MissedPad || f.result.outcome == Outcome::HitRollbar) ? 1 : 0;
  }
  std::printf("sea state 3, drift 0.21 m/s: %d of 20 seeds landed, %d unsafe\n", landed, unsafe);
  // THEN at least 19 of 20 land and none ends off the pad or on the roll-bar
  EXPECT_GE(landed, 19);
  EXPECT_EQ(unsafe, 0);
}

TEST(World, TheFaultsGustsBlowWhileTheLandingHappens) {
  // GIVEN the faults' strong gusts and no other wind, seeds 1-200
  int first_by_40 = 0, gusts_by_60 = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    Scenario sc;
    sc.seed = seed;
    sc.faults.strong_gusts = true;
    LandingController<double> controller(reference_pad<double>(), host_params(sc, LandingParams<double>{}));
    const World<LandingController<double>> world(sc, controller);
    ASSERT_EQ(world.wind().gust_count(), 3u);
    // WHEN the wind is followed over the first minute (a copy of the world's model, 0.1 s steps)
    WindModel w = world.wind();
    double first = -1.0;
    int gusts = 0;
    bool blowing = false;
    for (double t = 0.1; t <= 60.0 + 1e-9; t += 0.1) {
      const double speed = w.step(0.1).norm();
      if (speed > 0.5 && first < 0.0) first = t;
      if (speed > 0.5 && !blowing) ++gusts;
      blowing = speed > 0.5;
    }
    // THEN the first gust blows 5-40 s in (the median landing takes 37-50 s), and often a second by 60 s
    EXPECT_GE(first, 5.0) << seed;
    EXPECT_LE(first, 41.0) << seed;
    if (first >= 0.0 && first <= 41.0) ++first_by_40;
    if (gusts >= 2) ++gusts_by_60;
  }
  EXPECT_EQ(first_by_40, 200);
  EXPECT_GT(gusts_by_60, 40);
}

TEST(World, MotorsOffMeansFreeFall) {
  // GIVEN a controller that cuts the motors at once (a host sending motors_off), 20 m above the sea
  struct Cut {
    Setpoint<double> sp;
    Status push_vehicle_state(const VehicleState<double>&) noexcept { return Status::Ok; }
    Status push_tags(TimeS, Span<TagObservation<double>>) noexcept { return Status::Ok; }
    Status push_range(TimeS, double) noexcept { return Status::Ok; }
    Status push_vessel_fix(TimeS, const Vec3<double>&) noexcept { return Status::Ok; }
    Status push_land_detector(TimeS, bool) noexcept { return Status::Ok; }
    Setpoint<double> step(TimeS) noexcept {
      sp.valid = true;
      sp.motors_off = true;
      return sp;
    }
    LandingState state() const noexcept { return LandingState::Landing; }
    int retries() const noexcept { return 0; }
    LandingTelemetry<double> tel;
    const LandingTelemetry<double>& telemetry() const noexcept { return tel; }
  } cut;
  Scenario sc;
  sc.hs_m = 0.0;
  sc.start_height_m = 20.0;
  sc.start_distance_m = 30.0;  // over the water
  World<Cut> world(sc, cut);
  // WHEN 1 s passes
  const double z0 = world.quad().position_ned().z();
  while (world.time_s() < 1.0) ASSERT_TRUE(world.step());
  // THEN it fell as a body under gravity and linear drag, after the propellers spun down:
  // z = (g / c)(t - (1 - exp(-c t)) / c), c = drag / mass, less ~ g tau t for a spin-down tau
  const QuadrotorParams q;
  const double c = q.drag_vertical_n_per_mps / q.mass_kg, g = q.gravity_mps2, t = world.time_s();
  const double expected = g / c * (t - (1.0 - std::exp(-c * t)) / c) - g * q.spin_down_time_constant_s * t;
  const double fallen = world.quad().position_ned().z() - z0;
  std::printf("motors off for %.2f s: fell %.3f m (model %.3f m, vacuum %.3f m)\n", t, fallen, expected, 0.5 * g * t * t);
  EXPECT_NEAR(fallen, expected, 0.05 * expected);
  EXPECT_LT(fallen, 0.5 * g * t * t);
}

// NaN-aware equality of feed-forward components (NaN = "no feed-forward" on that axis).
bool same_axis(double a, double b) { return std::isnan(a) ? std::isnan(b) : a == b; }
bool same_ff(const Vec3<double>& a, const Vec3<double>& b) {
  return same_axis(a.x(), b.x()) && same_axis(a.y(), b.y()) && same_axis(a.z(), b.z());
}

TEST(World, TheDeckOracleFeedsTheTrueDeckMotionOnlyWhereItSays) {
  // GIVEN the paper's run at sea state 3 (seed 2), flown without the oracle, with it, and with it
  // only where the range sensor can measure
  Scenario sc;
  sc.seed = 2;
  const Flight off = fly(sc, LandingParams<double>{}, true);
  sc.deck_oracle = DeckOracle::Vertical;
  const Flight all = fly(sc, LandingParams<double>{}, true);
  sc.deck_oracle = DeckOracle::VerticalMeasured;
  const Flight measured = fly(sc, LandingParams<double>{}, true);
  // THEN without it the autopilot gets the controller's feed-forward on every tick
  for (const TickRecord& r : off.ticks) {
    ASSERT_FALSE(r.deck_oracle_active) << r.t_s;
    ASSERT_TRUE(same_ff(r.autopilot_v_ff_ned, r.sp_v_ff_ned)) << r.t_s;
    ASSERT_TRUE(same_ff(r.autopilot_a_ff_ned, r.sp_a_ff_ned)) << r.t_s;
  }
  // AND with it, in Compensation only, the controller's deck velocity is swapped for the true one and
  // the acceleration fed forward is the true deck's; elsewhere the controller's feed-forward stands
  int active = 0, blind_zone = 0;
  const TickRecord* prev = nullptr;
  for (const TickRecord& r : all.ticks) {
    if (r.deck_oracle_active) {
      ++active;
      ASSERT_EQ(r.state, LandingState::Compensation) << r.t_s;
      ASSERT_NE(r.compensation_phase, 3) << r.t_s;  // not in a back-off (it holds the world height on purpose)
      ASSERT_FALSE(r.blind_hold) << r.t_s;
      EXPECT_NEAR(r.autopilot_v_ff_ned.z() - r.sp_v_ff_ned.z(), r.pad_v_ned.z() - r.deck_vz_est, 1e-9) << r.t_s;
      EXPECT_TRUE(same_axis(r.autopilot_v_ff_ned.x(), r.sp_v_ff_ned.x()) &&
                  same_axis(r.autopilot_v_ff_ned.y(), r.sp_v_ff_ned.y()));
      if (prev != nullptr && prev->deck_oracle_active) {
        const double a_true = (r.pad_v_ned.z() - prev->pad_v_ned.z()) / (r.t_s - prev->t_s);
        EXPECT_NEAR(r.autopilot_a_ff_ned.z(), a_true, 0.05) << r.t_s;  // over 20 ms against 10 ms
      }
      if (r.height_true < 0.085) ++blind_zone;
      EXPECT_TRUE(same_axis(r.autopilot_a_ff_ned.x(), r.sp_a_ff_ned.x()) &&
                  same_axis(r.autopilot_a_ff_ned.y(), r.sp_a_ff_ned.y()));
    } else {
      ASSERT_TRUE(same_ff(r.autopilot_v_ff_ned, r.sp_v_ff_ned)) << r.t_s;
      ASSERT_TRUE(same_ff(r.autopilot_a_ff_ned, r.sp_a_ff_ned)) << r.t_s;
    }
    prev = &r;
  }
  EXPECT_GT(active, 100);
  EXPECT_GT(blind_zone, 0);  // through the range sensor's blind zone too
  // AND with it only where the range sensor could measure: never with the gear inside the blind zone
  // (dead zone 0.2 m at the nearest point in the beam, the sensor 0.1 m above the gear)
  int active_measured = 0;
  for (const TickRecord& r : measured.ticks) {
    if (!r.deck_oracle_active) continue;
    ++active_measured;
    EXPECT_GE(r.height_true, 0.085) << r.t_s;
  }
  EXPECT_GT(active_measured, 100);
}

TEST(World, ThePadOracleFeedsTheTruePadAccelerationScaledForTheAutopilot) {
  // GIVEN the paper's run at sea state 3 (seed 2), flown with the pad oracle on
  Scenario sc;
  sc.seed = 2;
  sc.pad_oracle = true;
  const Flight f = fly(sc, LandingParams<double>{}, true);
  const double scale = 1.0 + WorldParams{}.px4.xy_vel_d_acc;  // PX4's MPC_XY_VEL_D_ACC: 1.2
  ASSERT_NEAR(scale, 1.2, 1e-12);
  // THEN in Compensation, while deckland feeds a horizontal acceleration forward, the autopilot gets
  // the pad's true horizontal acceleration times (1 + D) instead; the vertical axis and every velocity
  // stay deckland's; elsewhere deckland's feed-forward stands untouched
  int active = 0, compared = 0;
  const TickRecord* prev = nullptr;
  for (const TickRecord& r : f.ticks) {
    ASSERT_FALSE(r.deck_oracle_active) << r.t_s;
    ASSERT_TRUE(same_ff(r.autopilot_v_ff_ned, r.sp_v_ff_ned)) << r.t_s;
    if (r.pad_oracle_active) {
      ++active;
      ASSERT_EQ(r.state, LandingState::Compensation) << r.t_s;
      ASSERT_TRUE(std::isfinite(r.sp_a_ff_ned.x()) && std::isfinite(r.sp_a_ff_ned.y())) << r.t_s;
      EXPECT_TRUE(same_axis(r.autopilot_a_ff_ned.z(), r.sp_a_ff_ned.z())) << r.t_s;
      if (prev != nullptr && prev->pad_oracle_active) {
        const Vec2<double> a_true = (r.pad_v_ned - prev->pad_v_ned).head<2>() / (r.t_s - prev->t_s);
        EXPECT_NEAR(r.autopilot_a_ff_ned.x(), scale * a_true.x(), 0.06) << r.t_s;  // over 20 ms against 10 ms
        EXPECT_NEAR(r.autopilot_a_ff_ned.y(), scale * a_true.y(), 0.06) << r.t_s;
        ++compared;
      }
    } else {
      ASSERT_TRUE(same_ff(r.autopilot_a_ff_ned, r.sp_a_ff_ned)) << r.t_s;
      if (r.state == LandingState::Compensation) {
        EXPECT_FALSE(std::isfinite(r.sp_a_ff_ned.x())) << r.t_s;
      }
    }
    prev = &r;
  }
  EXPECT_GT(active, 100);
  EXPECT_GT(compared, 100);
  // AND without it the autopilot gets deckland's acceleration on every tick
  sc.pad_oracle = false;
  for (const TickRecord& r : fly(sc, LandingParams<double>{}, true).ticks) {
    ASSERT_FALSE(r.pad_oracle_active) << r.t_s;
    ASSERT_TRUE(same_ff(r.autopilot_a_ff_ned, r.sp_a_ff_ned)) << r.t_s;
  }
}

TEST(World, TheDeckAccelerationPredictorIsFedForwardOnlyWhenSwitchedOn) {
  // GIVEN the paper's run at sea state 3 (seed 2), flown with the defaults and with
  // LandingParams::deck_accel_prediction on
  Scenario sc;
  sc.seed = 2;
  const Flight off = fly(sc, LandingParams<double>{}, true);
  LandingParams<double> on_params;
  on_params.deck_accel_prediction = true;
  LandingController<double> controller(reference_pad<double>(), host_params(sc, on_params));
  ASSERT_EQ(controller.config_status(), Status::Ok);
  World<LandingController<double>> world(sc, controller);
  // THEN with the defaults it is never used
  for (const TickRecord& r : off.ticks) ASSERT_FALSE(r.deck_accel_predicted) << r.t_s;
  // AND switched on, on the ticks it says so, in Compensation only, the vertical acceleration fed
  // forward is the predictor's at that tick, through the range sensor's blind zone too; and it lands
  int used = 0, blind_zone = 0;
  while (world.step()) {
    if (!world.control_tick()) continue;
    const TickRecord& r = world.last_record();
    if (!r.deck_accel_predicted) continue;
    ++used;
    ASSERT_EQ(r.state, LandingState::Compensation) << r.t_s;
    double a = 0.0;
    ASSERT_EQ(controller.deck_accel_predictor().predict(r.t_s, a), Status::Ok) << r.t_s;
    EXPECT_NEAR(r.sp_a_ff_ned.z(), a, 1e-9) << r.t_s;
    if (r.height_true < 0.085) ++blind_zone;
  }
  EXPECT_GT(used, 100);
  EXPECT_GT(blind_zone, 0);
  EXPECT_EQ(world.result().outcome, Outcome::Landed);
}

}  // namespace
}  // namespace deckland::sim
