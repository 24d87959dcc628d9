// Tests of control/slanted_descent.hpp (Eqs. 15-16 generalised to the horizontal distance).
#include "deckland/control/slanted_descent.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "deckland/control/placement.hpp"
#include "deckland/core/frames.hpp"

namespace deckland {
namespace {

template <typename T>
class SlantedDescentTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(SlantedDescentTyped, Scalars);

TYPED_TEST(SlantedDescentTyped, EndpointsMonotoneAndClamped) {
  using Scalar = TypeParam;
  SlantedDescent<Scalar> sd;
  // GIVEN tracking starting 6 m above a deck at NED z = 0.5, 2 m from the pad
  const Scalar deck_z = Scalar(0.5), vehicle_z = Scalar(-5.5), d0 = Scalar(2);
  ASSERT_EQ(sd.start(vehicle_z, deck_z, d0), Status::Ok);
  const Scalar z_end = deck_z - sd.params().end_height_above_deck_m;  // 1.5 m above the deck
  // THEN the reference is the start altitude at d0 and z_max at 0,
  EXPECT_NEAR(static_cast<double>(sd.reference(d0).z_ref_m), static_cast<double>(vehicle_z), 1e-6);
  EXPECT_NEAR(static_cast<double>(sd.reference(Scalar(0)).z_ref_m), static_cast<double>(z_end), 1e-6);
  EXPECT_NEAR(static_cast<double>(sd.reference(d0 / 2).z_ref_m), static_cast<double>((vehicle_z + z_end) / 2), 1e-5);
  // clamped beyond both ends,
  EXPECT_EQ(sd.reference(Scalar(50)).z_ref_m, vehicle_z);
  // and monotone: it descends (NED z grows) as the distance shrinks.
  Scalar prev = sd.reference(Scalar(3)).z_ref_m;
  for (int i = 300; i >= 0; --i) {
    const auto out = sd.reference(static_cast<Scalar>(i) / Scalar(100));
    ASSERT_EQ(out.status, Status::Ok);
    EXPECT_GE(out.z_ref_m, prev);
    EXPECT_GE(out.z_ref_m, vehicle_z);
    EXPECT_LE(out.z_ref_m, z_end);
    prev = out.z_ref_m;
  }
  EXPECT_LT(static_cast<double>(sd.slope()), 0.0);
}

TEST(SlantedDescent, WellDefinedAtVesselYawZeroAndPi) {
  // GIVEN the vehicle placed by Eqs. 10-11 in front of a vessel heading 0 or pi (where the paper's
  // Eq. 16 divides by R sin(psi) = 0)
  const PlacementParams<double> placement;
  for (const double yaw : {0.0, kPi<double>, kPi<double> / 2, -kPi<double> / 2, 0.3}) {
    const Vec2<double> pad(4.0, -2.0);
    const auto p = placement_setpoint(Vec2<double>(0.0, 0.0), pad, yaw, placement);
    ASSERT_EQ(p.status, Status::Ok);
    const double d0 = (pad - p.p_xy_sp_m).norm();
    SlantedDescent<double> sd;
    ASSERT_EQ(sd.start(-6.0, 0.4, d0), Status::Ok);
    // THEN the reference is finite and the same for every heading
    for (double f = 0.0; f <= 1.0; f += 0.1) {
      const auto out = sd.reference(f * d0);
      EXPECT_EQ(out.status, Status::Ok);
      EXPECT_TRUE(std::isfinite(out.z_ref_m)) << yaw;
      EXPECT_NEAR(out.z_ref_m, -6.0 + (1.0 - f) * (0.4 - 1.5 + 6.0), 1e-9) << yaw;
    }
  }
}

TEST(SlantedDescent, ZeroStartDistanceAndNoClimb) {
  SlantedDescent<double> sd;
  // GIVEN tracking starting right over the pad: the end altitude at once
  ASSERT_EQ(sd.start(-6.0, 0.0, 0.0), Status::Ok);
  EXPECT_EQ(sd.reference(0.0).z_ref_m, -1.5);
  EXPECT_EQ(sd.reference(1.0).z_ref_m, -1.5);
  EXPECT_EQ(sd.slope(), 0.0);
  // GIVEN a vehicle already lower than z_max: hold, never climb
  ASSERT_EQ(sd.start(-1.0, 0.0, 2.0), Status::Ok);
  EXPECT_EQ(sd.z_end_m(), -1.0);
  for (double d = 2.0; d >= 0.0; d -= 0.25) EXPECT_EQ(sd.reference(d).z_ref_m, -1.0);
}

TEST(SlantedDescent, BadInputs) {
  SlantedDescent<double> sd;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(sd.reference(1.0).status, Status::NotInitialized);
  EXPECT_EQ(sd.reference(1.0).z_ref_m, 0.0);
  EXPECT_EQ(sd.start(nan, 0.0, 1.0), Status::NonFinite);
  EXPECT_EQ(sd.start(-5.0, 0.0, -1.0), Status::InvalidArgument);
  EXPECT_EQ(sd.start(1.0, 0.0, 1.0), Status::InvalidArgument);  // deck above the vehicle
  EXPECT_FALSE(sd.started());
  ASSERT_EQ(sd.start(-5.0, 0.0, 2.0), Status::Ok);
  auto out = sd.reference(nan);
  EXPECT_EQ(out.status, Status::NonFinite);
  EXPECT_EQ(out.z_ref_m, -5.0);
  out = sd.reference(-1.0);
  EXPECT_EQ(out.status, Status::InvalidArgument);
  EXPECT_EQ(out.z_ref_m, -5.0);
  SlantedDescentParams<double> bad;
  bad.end_height_above_deck_m = 0.0;
  EXPECT_STREQ(bad.validate(), "end_height_above_deck_m");
  bad = {};
  bad.min_start_distance_m = nan;
  EXPECT_STREQ(bad.validate(), "min_start_distance_m");
  SlantedDescent<double> invalid(bad);
  EXPECT_EQ(invalid.start(-5.0, 0.0, 2.0), Status::InvalidParams);
  // The free function of Eqs. 15-16 itself
  EXPECT_DOUBLE_EQ(slanted_reference_z_eq15_16(1.0, 4.0, -6.0, -2.0), -3.0);
}

}  // namespace
}  // namespace deckland
