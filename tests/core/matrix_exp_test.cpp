// tests for deckland/core/matrix_exp.hpp
#include "deckland/core/matrix_exp.hpp"

#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>
#include <cmath>
#include <limits>

#include "alloc_counter.hpp"
#include "deckland/sim/random.hpp"

namespace deckland {
namespace {

TEST(MatrixExp, MatchesEigensMatrixExponential) {
  // GIVEN random 4x4 and 8x8 matrices of 1-norm from 1e-6 to 50
  // WHEN expm() takes their exponential
  // THEN it equals Eigen's (Pade-based) to 1e-12 relative.
  sim::Rng rng(5);
  for (int trial = 0; trial < 40; ++trial) {
    const double scale = std::pow(10.0, rng.uniform(-6.0, 1.7));
    Eigen::Matrix4d A4;
    Eigen::Matrix<double, 8, 8> A8;
    for (int i = 0; i < 16; ++i) A4(i) = rng.normal();
    for (int i = 0; i < 64; ++i) A8(i) = rng.normal();
    A4 *= scale / A4.cwiseAbs().colwise().sum().maxCoeff();
    A8 *= scale / A8.cwiseAbs().colwise().sum().maxCoeff();
    Eigen::Matrix4d E4;
    Eigen::Matrix<double, 8, 8> E8;
    ASSERT_TRUE(expm(A4, E4));
    ASSERT_TRUE(expm(A8, E8));
    const Eigen::Matrix4d R4 = A4.exp();
    const Eigen::Matrix<double, 8, 8> R8 = A8.exp();
    EXPECT_LE((E4 - R4).norm(), 1e-12 * R4.norm()) << "norm " << scale;
    EXPECT_LE((E8 - R8).norm(), 1e-12 * R8.norm()) << "norm " << scale;
  }
}

TEST(MatrixExp, ClosedFormsAndFloat) {
  // GIVEN a nilpotent matrix and a rotation generator
  // THEN the exponentials are I + N and the rotation, in double and in float.
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  N(0, 1) = 2.0;
  N(1, 2) = 3.0;
  Eigen::Matrix3d E;
  ASSERT_TRUE(expm(N, E));
  Eigen::Matrix3d ref = Eigen::Matrix3d::Identity() + N + 0.5 * N * N;
  EXPECT_LE((E - ref).norm(), 1e-14 * ref.norm());
  Eigen::Matrix2f W;
  W << 0.0f, -1.2f, 1.2f, 0.0f;
  Eigen::Matrix2f Ef;
  ASSERT_TRUE(expm(W, Ef));
  EXPECT_NEAR(Ef(0, 0), std::cos(1.2f), 1e-6f);
  EXPECT_NEAR(Ef(1, 0), std::sin(1.2f), 1e-6f);
  EXPECT_NEAR(Ef(0, 1), -std::sin(1.2f), 1e-6f);
}

TEST(MatrixExp, RefusesNonFiniteAndHugeInputsAndAllocatesNothing) {
  // GIVEN NaN, Inf and a norm beyond 60 halvings
  // THEN expm() answers false and leaves the output as it was; a normal call allocates nothing.
  Eigen::Matrix2d E = Eigen::Matrix2d::Constant(7.0);
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  A(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(expm(A, E));
  A(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(expm(A, E));
  A(0, 1) = 1e30;
  EXPECT_FALSE(expm(A, E));
  EXPECT_EQ(E, Eigen::Matrix2d::Constant(7.0));
  A(0, 1) = 0.5;
  test::NoAllocScope counter;
  EXPECT_TRUE(expm(A, E));
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_DOUBLE_EQ(E(0, 1), 0.5);
}

}  // namespace
}  // namespace deckland
