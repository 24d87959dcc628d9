// deckland/core/matrix_exp.hpp — exponential of a small fixed-size matrix, for exact discretisation.
//
// expm() is scaling and squaring with a Taylor series: A is halved until its 1-norm is at most 0.5,
// the series is summed to order 12 (truncation under 0.5^13 / 13! ~ 2e-14 relative, about 100 times
// double's epsilon), and the result is squared back. Meant for the few-state models of the filters,
// called on blocks of norm <= ~1 (HeaveFilter's Van Loan block, scaled so): every squaring doubles the
// relative error, and a large norm dominated by one block (a process-noise block far above the
// dynamics) would shrink the others below precision. Not a general-purpose expm (no Pade, no balancing).
//
// Real-time: fixed-size Eigen only, no allocation, bounded loops (at most kMaxSquarings squarings).
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace deckland {

/// exp(A) into E. False (E untouched) when A is not finite or its norm needs more than 60 halvings
/// (a norm beyond ~5e17: never a filter's model); true otherwise.
template <typename Scalar, int N>
[[nodiscard]] inline bool expm(const Eigen::Matrix<Scalar, N, N>& A, Eigen::Matrix<Scalar, N, N>& E) noexcept {
  using Mat = Eigen::Matrix<Scalar, N, N>;
  constexpr int kMaxSquarings = 60;
  constexpr int kOrder = 12;
  if (!A.allFinite()) return false;
  const Scalar norm = A.cwiseAbs().colwise().sum().maxCoeff();  // 1-norm
  int s = 0;
  Scalar scale = Scalar(1);
  while (norm * scale > Scalar(0.5)) {
    if (++s > kMaxSquarings) return false;
    scale *= Scalar(0.5);
  }
  const Mat As = A * scale;
  // Horner: I + As (I + As/2 (I + As/3 (...)))
  Mat R = Mat::Identity();
  for (int k = kOrder; k >= 1; --k) R = Mat::Identity() + (As * R) / Scalar(k);
  for (int i = 0; i < s; ++i) R = (R * R).eval();
  if (!R.allFinite()) return false;
  E = R;
  return true;
}

}  // namespace deckland
