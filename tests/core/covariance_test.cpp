// The shared covariance helpers of core/covariance.hpp.
#include "deckland/core/covariance.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "alloc_counter.hpp"
#include "deckland/core/types.hpp"

namespace deckland {
namespace {

TEST(Symmetrize, AverageOfTheTwoTrianglesExactlySymmetricWithoutAliasing) {
  // GIVEN a 3x3 whose triangles differ (as round-off leaves them, but large enough to see)
  Mat3<double> P;
  P << 4, 1, 2,  //
      3, 5, 6,   //
      0, 8, 9;
  // WHEN symmetrised in place
  symmetrize(P);
  // THEN each off-diagonal pair is the mean of the two entries (aliasing would give P(1,0) = (3 + 2) / 2)
  EXPECT_DOUBLE_EQ(P(0, 1), 2.0);
  EXPECT_DOUBLE_EQ(P(1, 0), 2.0);
  EXPECT_DOUBLE_EQ(P(0, 2), 1.0);
  EXPECT_DOUBLE_EQ(P(2, 0), 1.0);
  EXPECT_DOUBLE_EQ(P(1, 2), 7.0);
  EXPECT_DOUBLE_EQ(P(2, 1), 7.0);
  // AND the diagonal is untouched, the result exactly symmetric
  EXPECT_EQ(P.diagonal(), Vec3<double>(4, 5, 9));
  EXPECT_TRUE(P == P.transpose());
}

TEST(IsCovariance, AcceptsSymmetricPsdIncludingZeroAndRankDeficient) {
  EXPECT_TRUE(is_covariance(Mat3<double>(Mat3<double>::Identity())));
  EXPECT_TRUE(is_covariance(Mat3<double>(Mat3<double>::Zero())));  // an exact measurement
  const Vec3<double> v(1, 2, 3);
  EXPECT_TRUE(is_covariance(Mat3<double>(v * v.transpose())));  // rank 1, PSD
  Mat6<double> C = Mat6<double>::Identity() * 1e-4;
  C(0, 5) = C(5, 0) = 5e-5;
  EXPECT_TRUE(is_covariance(C));
  EXPECT_TRUE(is_covariance(Mat3<float>(Mat3<float>::Identity())));
}

TEST(IsCovariance, RefusesAsymmetricIndefiniteNegativeAndNonFinite) {
  Mat3<double> asym = Mat3<double>::Identity();
  asym(0, 1) = 0.5;  // (1, 0) stays 0
  EXPECT_FALSE(is_covariance(asym));
  Mat3<double> neg = Mat3<double>::Identity();
  neg(2, 2) = -1.0;
  EXPECT_FALSE(is_covariance(neg));
  // every diagonal positive, yet indefinite: eigenvalues 1 +- 2
  Mat2<double> indef;
  indef << 1, 2, 2, 1;
  EXPECT_FALSE(is_covariance(indef));
  Mat3<double> nan = Mat3<double>::Identity();
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(is_covariance(nan));
  Mat3<double> inf = Mat3<double>::Identity();
  inf(0, 2) = inf(2, 0) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(is_covariance(inf));
}

TEST(IsCovariance, RoundOffToleranceIsRelativeToTheLargestEntry) {
  // GIVEN a large covariance whose asymmetry and smallest eigenvalue are round-off of its scale
  Mat3<double> C = Mat3<double>::Identity() * 1e6;
  C(0, 1) = 1e-5;  // 1e-11 relative: round-off
  EXPECT_TRUE(is_covariance(C));
  C(0, 1) = 10.0;  // 1e-5 relative: not round-off
  EXPECT_FALSE(is_covariance(C));
}

TEST(IsCovariance, AllocatesNothing) {
  Mat6<double> C = Mat6<double>::Identity();
  C(1, 2) = C(2, 1) = 0.3;
  bool ok = false;
  {
    const test::NoAllocScope guard;
    ok = is_covariance(C);
    symmetrize(C);
    EXPECT_EQ(guard.allocations(), 0u);
  }
  EXPECT_TRUE(ok);
}

}  // namespace
}  // namespace deckland
