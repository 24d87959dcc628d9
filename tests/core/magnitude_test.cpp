// Tests for deckland/core/magnitude.hpp.
#include "deckland/core/magnitude.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "deckland/core/types.hpp"

namespace deckland {
namespace {

TEST(Magnitude, ComponentsBelowIsStrictOnEveryComponentAndFalseForNaN) {
  EXPECT_TRUE(components_below(Vec3<double>(1.0, -2.0, 3.0), kMaxCoordinateM));
  EXPECT_TRUE(components_below(Vec3<double>(0.0, -(kMaxCoordinateM - 1.0), 0.0), kMaxCoordinateM));
  EXPECT_FALSE(components_below(Vec3<double>(0.0, 0.0, kMaxCoordinateM), kMaxCoordinateM));  // at the bound
  EXPECT_FALSE(components_below(Vec3<double>(-kMaxCoordinateM, 0.0, 0.0), kMaxCoordinateM));
  EXPECT_FALSE(components_below(Vec2<double>(0.0, std::numeric_limits<double>::quiet_NaN()), kMaxSpeedMps));
  EXPECT_FALSE(components_below(Vec2<double>(std::numeric_limits<double>::infinity(), 0.0), kMaxSpeedMps));
  EXPECT_FALSE(components_below(Vec2<float>(0.0f, 1e3f), kMaxSpeedMps));
  EXPECT_TRUE(components_below(Vec2<float>(0.0f, 999.0f), kMaxSpeedMps));
}

}  // namespace
}  // namespace deckland
