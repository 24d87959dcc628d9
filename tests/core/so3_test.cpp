#include "deckland/core/so3.hpp"

#include <gtest/gtest.h>

#include "deckland/core/frames.hpp"
#include "test_helpers.hpp"

namespace deckland {
namespace {

using test::matrices_near;

template <typename T>
class So3Typed : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(So3Typed, Scalars);

TYPED_TEST(So3Typed, ExpLogRoundTripAtSmallMediumAndNearPiAngles) {
  using S = TypeParam;
  const S tol = std::is_same_v<S, float> ? S(2e-4) : S(1e-9);
  for (const S angle : {S(0), S(1e-7), S(1e-3), S(0.5), S(2.0), S(3.1)}) {
    const Vec3<S> w = angle * Vec3<S>(S(1), S(-2), S(0.5)).normalized();
    const Mat3<S> R = so3_exp<S>(w);
    EXPECT_TRUE(is_rotation<S>(R, S(1e-4))) << "angle " << angle;
    EXPECT_TRUE(matrices_near(so3_log<S>(R), w, tol)) << "angle " << angle;
    EXPECT_NEAR(rotation_angle<S>(R), angle, tol);
  }
}

TYPED_TEST(So3Typed, ExpAgreesWithEigenAngleAxis) {
  using S = TypeParam;
  const Vec3<S> axis = Vec3<S>(S(0.2), S(0.9), S(-0.3)).normalized();
  const Mat3<S> expected = Eigen::AngleAxis<S>(S(1.1), axis).toRotationMatrix();
  EXPECT_TRUE(matrices_near(so3_exp<S>(S(1.1) * axis), expected, 1e-6));
}

TEST(So3, SkewIsTheCrossProduct) {
  const Vec3<double> a(1, 2, 3), b(-4, 0.5, 2);
  EXPECT_TRUE(matrices_near(skew(a) * b, a.cross(b), 1e-15));
}

TEST(So3, IsRotationRejectsReflectionsScalingAndNaN) {
  EXPECT_TRUE(is_rotation<double>(rotation_from_euler(0.1, 0.2, 0.3)));
  EXPECT_FALSE(is_rotation<double>(Vec3<double>(1, 1, -1).asDiagonal()));  // reflection
  EXPECT_FALSE(is_rotation<double>(1.01 * Mat3<double>::Identity()));
  Mat3<double> nan = Mat3<double>::Identity();
  nan(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(is_rotation<double>(nan));
}

TEST(So3, IsUnitQuaternionAcceptsOnlyNormsNearOne) {
  EXPECT_TRUE(is_unit_quaternion(Quat<double>::Identity()));
  EXPECT_TRUE(is_unit_quaternion(Quat<double>(1.0 + 0.9 * kUnitQuaternionNormTolerance, 0, 0, 0)));
  EXPECT_TRUE(is_unit_quaternion(Quat<double>(1.0 - 0.9 * kUnitQuaternionNormTolerance, 0, 0, 0)));
  EXPECT_FALSE(is_unit_quaternion(Quat<double>(1.0 + 1.1 * kUnitQuaternionNormTolerance, 0, 0, 0)));
  EXPECT_FALSE(is_unit_quaternion(Quat<double>(0, 0, 0, 0)));  // a zero quaternion is no rotation
  EXPECT_FALSE(is_unit_quaternion(Quat<double>(std::numeric_limits<double>::quiet_NaN(), 0, 0, 0)));
  EXPECT_FALSE(is_unit_quaternion(Quat<double>(std::numeric_limits<double>::infinity(), 0, 0, 0)));
  EXPECT_TRUE(is_unit_quaternion(Quat<float>(0.5f, 0.5f, 0.5f, 0.5f)));
}

TEST(So3, NormalizeUnitQuaternionNormalisesOnlyWhatIsUnitQuaternionAccepts) {
  Quat<double> near(1.0 + 0.5 * kUnitQuaternionNormTolerance, 0, 0, 0);
  ASSERT_TRUE(normalize_unit_quaternion(near));
  EXPECT_NEAR(near.norm(), 1.0, 1e-15);
  EXPECT_DOUBLE_EQ(near.w(), 1.0);
  Quat<double> far(0.3, 0.4, 0, 0);  // norm 0.5
  EXPECT_FALSE(normalize_unit_quaternion(far));
  EXPECT_EQ(far.coeffs(), Quat<double>(0.3, 0.4, 0, 0).coeffs());  // left as it was
  Quat<double> nan(std::numeric_limits<double>::quiet_NaN(), 0, 0, 0);
  EXPECT_FALSE(normalize_unit_quaternion(nan));
}

TEST(So3, ProjectToRotationIsTheChordalMeanOfTwoRotations) {
  // the chordal mean of rotations by +a and -a about one axis is the identity
  const Mat3<double> A = so3_exp<double>(Vec3<double>(0, 0, 0.4));
  const Mat3<double> B = so3_exp<double>(Vec3<double>(0, 0, -0.4));
  EXPECT_TRUE(matrices_near(project_to_rotation<double>(0.5 * (A + B)), Mat3<double>::Identity(), 1e-12));
  // and it never returns a reflection
  EXPECT_GT(project_to_rotation<double>(Vec3<double>(1, 1, -1).asDiagonal()).determinant(), 0.0);
}

TEST(So3, RotationDistanceIsSymmetric) {
  const Mat3<double> A = rotation_from_euler(0.1, 0.2, 0.3);
  const Mat3<double> B = rotation_from_euler(-0.2, 0.1, 0.9);
  EXPECT_NEAR(rotation_distance(A, B), rotation_distance(B, A), 1e-12);
  EXPECT_NEAR(rotation_distance(A, A), 0.0, 1e-12);
}

}  // namespace
}  // namespace deckland
