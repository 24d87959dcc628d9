// deckland/estimation/deck_accel_predictor.hpp — the deck's vertical acceleration, now and up to 1 s ahead.
//
// Beyond the paper. A vehicle tracking a heaving deck needs the deck's
// acceleration fed forward: its own vertical loop lags, and every m/s^2 it
// does not know of becomes closing speed at contact. The heave filter's Singer
// state (heave_filter.hpp) is a poor acceleration estimate (at sea state 3 an
// rms error of 0.71 m/s^2 against a true sd of 1.01, 0.18 s late), and an
// autoregressive model of the heave (deck_predictor.hpp) differentiated twice
// is worse. With the TRUE deck acceleration fed forward (and the controller's
// own velocity) the touchdown speed p95 falls from 0.56-0.59 to 0.37-0.40 m/s
// at sea state 2 (measured on a patched copy of the simulator, not in the
// repository: README, "What limits the touchdown speed").
//
// Method: a direct multi-step linear (Wiener) predictor learnt online. The
// deck's vertical position (NED z, m), from any source at any rate, is
// resampled on a uniform grid (sample_period_s, linear interpolation between
// consecutive inputs; a gap over max_gap_s, 0.15 s by default, restarts the
// history instead, so that no straight line bridged across a sensor dropout
// is learnt or read as deck motion). The deck acceleration at grid sample u is known, a
// little later, from the samples around it: the second derivative of a
// least-squares quadratic over u - m .. u + m (m = smoothing_half_samples;
// acceleration_from_samples()). For every horizon k = 0 .. Heads - 1, a linear
// map w_k from History samples (as differences to the newest of them, so the
// deck's mean height and a slowly wandering altitude estimate drop out) to the
// acceleration m + 1 + k samples after the newest of them is fitted by
// exponentially forgotten least squares (memory_s) with a small ridge; all
// horizons share one normal matrix and are solved together at each grid
// sample. The target's samples are never among the features: when they
// overlapped, the fit learnt to reproduce the input noise (with 2 cm of noise
// its error now was 0.70 m/s^2 at sea state 2 instead of 0.50). predict(t)
// evaluates the maps on features ending early enough for t to be at least
// m + 1 samples past them, and interpolates between horizons. Without new
// input (the range sensor blind at touchdown) the same samples serve t up to
// horizon_s() past the newest one.
//
// Measured (5 seeds x 90 s of the simulated catamaran's pad z at 30 Hz with
// 1 cm noise, from 40 s on): rms error at the newest input 0.30 / 0.50 / 0.58
// m/s^2 at sea states 2 / 3 / 4, 0.25 s ahead 0.32 / 0.51 / 0.60, against a
// true sd of 0.65 / 0.89 / 1.05 (tests/estimation print one such figure). The
// acceleration the smoothing cannot see (the hull's high-frequency heave) stays
// unpredicted, and the error grows fast with the input noise (2 cm: 0.50 /
// 0.68 / 0.70). On the landing controller's own deck estimate (range readings
// beyond the trusted range are noisier) its error at sea state 3 was 0.70
// m/s^2, no better than the heave filter's 0.71, though without its 0.18-s lag: see
// LandingParams::deck_accel_prediction for what it does to the landings.
//
// Units: s, m, m/s^2. No allocation; noexcept; fixed capacity; the per-sample
// work is bounded (one (History-1)^2 rank-one update and one fixed-size LDLT).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include <Eigen/Cholesky>

#include "deckland/core/status.hpp"
#include "deckland/core/time.hpp"
#include "deckland/core/types.hpp"
#include "deckland/estimation/uniform_grid.hpp"

namespace deckland {

template <typename Scalar_ = double>
struct DeckAccelPredictorParams {
  using Scalar = Scalar_;
  double sample_period_s = 1.0 / 15.0;  ///< s, the grid (15 Hz); 1e-3..0.5
  int smoothing_half_samples = 3;       ///< grid samples each side of the acceleration fit (3: +-0.2 s); 1..kMaxHalf
  double memory_s = 60.0;               ///< s, time constant of the forgetting; > 10 sample periods
  double warmup_s = 5.0;                ///< s of fitted samples before predictions count as healthy; >= 0
  double max_gap_s = 0.15;              ///< s, longer without input: the fit stays, the history restarts; <= 60
  Scalar ridge = Scalar(1e-3);          ///< ridge, relative to the normal matrix's mean diagonal; [1e-6, 1]
  Scalar max_abs_accel_mps2 = Scalar(20);  ///< m/s^2: a prediction beyond this is refused (OutOfRange); > 0

  static constexpr int kMaxHalf = 8;

  [[nodiscard]] const char* validate() const noexcept {
    if (!(std::isfinite(sample_period_s) && sample_period_s >= 1e-3 && sample_period_s <= 0.5)) return "sample_period_s";
    if (!(smoothing_half_samples >= 1 && smoothing_half_samples <= kMaxHalf)) return "smoothing_half_samples";
    if (!(std::isfinite(memory_s) && memory_s > 10.0 * sample_period_s && memory_s <= 1e5)) return "memory_s";
    if (!(std::isfinite(warmup_s) && warmup_s >= 0.0 && warmup_s <= 1e5)) return "warmup_s";
    if (!(std::isfinite(max_gap_s) && max_gap_s > sample_period_s && max_gap_s <= 60.0 &&
          max_gap_s <= 1e4 * sample_period_s))
      return "max_gap_s";
    // a ridge of 0 left the normal matrix of a narrow-band deck singular (LDLT then divides by ~1e-17)
    if (!(std::isfinite(ridge) && ridge >= Scalar(1e-6) && ridge <= Scalar(1))) return "ridge";
    if (!(std::isfinite(max_abs_accel_mps2) && max_abs_accel_mps2 > Scalar(0))) return "max_abs_accel_mps2";
    return nullptr;
  }
};

/// Deck vertical acceleration (m/s^2) at the centre of 2m + 1 samples spaced g seconds: the second
/// derivative of their least-squares quadratic, sum_i c_i z_i with c_i = 2 (i^2 - S2 / n) / (g^2 (S4 - S2^2 / n)),
/// i = -m..m, n = 2m + 1, S2 = sum i^2, S4 = sum i^4. z: oldest first. m >= 1, g > 0.
template <typename Scalar, std::size_t N>
[[nodiscard]] Scalar acceleration_from_samples(const std::array<Scalar, N>& z, int m, double g) noexcept {
  const Scalar n = Scalar(2 * m + 1);
  Scalar s2 = 0, s4 = 0;
  for (int i = -m; i <= m; ++i) {
    s2 += Scalar(i * i);
    s4 += Scalar(i * i) * Scalar(i * i);
  }
  const Scalar den = Scalar(g * g) * (s4 - s2 * s2 / n);
  // relative to the centre sample (exact: the weights sum to zero), so a large z costs no precision
  const Scalar zc = z[static_cast<std::size_t>(m)];
  Scalar a = 0;
  for (int i = -m; i <= m; ++i) a += (Scalar(i * i) - s2 / n) * (z[static_cast<std::size_t>(i + m)] - zc);
  return Scalar(2) * a / den;
}

template <typename Scalar_ = double, int History_ = 36, int Heads_ = 12>
class DeckAccelPredictor {
 public:
  using Scalar = Scalar_;
  using Params = DeckAccelPredictorParams<Scalar>;
  static constexpr int History = History_;  ///< grid samples the maps read (36 at 15 Hz: 2.4 s)
  static constexpr int Heads = Heads_;      ///< horizons 0 .. Heads - 1 grid periods (12 at 15 Hz: 0 .. 0.73 s)
  static constexpr int kFeatures = History - 1;
  static_assert(History >= 3 && History <= 64, "History between 3 and 64 samples");
  static_assert(Heads >= 1 && Heads <= 32, "Heads between 1 and 32");
  using VecF = Eigen::Matrix<Scalar, kFeatures, 1>;
  using MatF = Eigen::Matrix<Scalar, kFeatures, kFeatures>;
  using MatW = Eigen::Matrix<Scalar, kFeatures, Heads>;
  /// m: the largest |deck z| push() accepts (OutOfRange beyond).
  static constexpr Scalar kMaxAbsZ_m = Scalar(1e4);

  /// Params that fail validate() are kept aside (config_ok() false): push() answers InvalidParams,
  /// predict() NotInitialized with a zero.
  explicit DeckAccelPredictor(const Params& p = {}) noexcept
      : p_(p.validate() == nullptr ? p : Params{}),
        config_ok_(p.validate() == nullptr),
        grid_(p_.sample_period_s, p_.max_gap_s, double(kMaxAbsZ_m)) {
    reset();
  }

  [[nodiscard]] bool config_ok() const noexcept { return config_ok_; }

  /// Forgets the fit and the history.
  void reset() noexcept {
    A_.setZero();
    B_.setZero();
    W_.setZero();
    fitted_ = false;
    fitted_s_ = 0.0;
    restart_history();
    grid_.reset();
  }

  /// Adds one measurement of the deck's vertical position (NED z, m) at t. Returns InvalidParams,
  /// TimeNonFinite, NonFinite, TimeOutOfOrder, TimeRepeated, OutOfRange (|z_m| > kMaxAbsZ_m),
  /// InvalidArgument (a stamp too large for the grid to advance) — nothing changed — or TimeGap
  /// (accepted; the history restarted, the fit kept) or Ok (UniformGrid::push).
  [[nodiscard]] Status push(TimeS t, Scalar z_m) noexcept {
    if (!config_ok_) return Status::InvalidParams;
    return grid_.push(
        t, z_m, [this](Scalar) { restart_history(); }, [this](Scalar z) { add_grid_sample(z); });
  }

  /// The deck's vertical acceleration (NED, down positive, m/s^2) predicted at t. t before the newest
  /// grid sample gives the horizon-0 value. Statuses, with a_mps2 = 0 on anything but Ok:
  /// NotInitialized (not healthy(): no fit yet, or fewer than History + smoothing_half_samples + 1
  /// samples since the history (re)started), TimeNonFinite, OutOfRange (t more than horizon_s() past the newest sample, or a
  /// prediction beyond max_abs_accel_mps2), NonFinite.
  [[nodiscard]] Status predict(TimeS t, Scalar& a_mps2) const noexcept {
    a_mps2 = Scalar(0);
    if (!std::isfinite(t)) return Status::TimeNonFinite;
    if (!healthy()) return Status::NotInitialized;
    // target time in grid periods past the newest sample; the maps start m + 1 periods past their
    // features, so a nearer target is predicted from features that end before the newest sample
    const int m = p_.smoothing_half_samples;
    const double ahead = std::max(0.0, (t - grid_.newest_s()) / p_.sample_period_s);
    if (!(ahead <= double(m + Heads))) return Status::OutOfRange;
    const int back = std::max(0, static_cast<int>(std::ceil(double(m + 1) - ahead)));
    const double k_f = ahead + double(back) - double(m + 1);  // in [0, Heads - 1]
    VecF x;
    features(back, x);
    const int k0 = std::clamp(static_cast<int>(std::floor(k_f)), 0, Heads - 1);
    const int k1 = std::min(k0 + 1, Heads - 1);
    const Scalar f = Scalar(std::clamp(k_f - double(k0), 0.0, 1.0));
    const Scalar a = (Scalar(1) - f) * W_.col(k0).dot(x) + f * W_.col(k1).dot(x);
    if (!std::isfinite(a)) return Status::NonFinite;
    if (!(std::abs(a) <= p_.max_abs_accel_mps2)) return Status::OutOfRange;
    a_mps2 = a;
    return Status::Ok;
  }

  /// True when the maps have been fitted on at least warmup_s of samples and the current history
  /// holds History + smoothing_half_samples + 1 samples (what predict() reads).
  [[nodiscard]] bool healthy() const noexcept {
    return fitted_ && n_hist_ >= History + p_.smoothing_half_samples + 1 && fitted_s_ >= p_.warmup_s;
  }
  /// s: the furthest predict() answers past the newest grid sample.
  [[nodiscard]] double horizon_s() const noexcept {
    return double(p_.smoothing_half_samples + Heads) * p_.sample_period_s;
  }
  /// Time of the newest grid sample (s); NaN before any input.
  [[nodiscard]] TimeS newest_sample_s() const noexcept {
    return n_hist_ == 0 ? std::numeric_limits<double>::quiet_NaN() : grid_.newest_s();
  }
  /// The deck acceleration at the sample smoothing_half_samples before the newest one, from the
  /// samples around it (the fit's target), m/s^2; NaN without enough samples.
  [[nodiscard]] Scalar smoothed_past_accel_mps2() const noexcept {
    const int m = p_.smoothing_half_samples;
    if (n_hist_ < 2 * m + 1) return std::numeric_limits<Scalar>::quiet_NaN();
    return target(0);
  }
  [[nodiscard]] const MatW& weights() const noexcept { return W_; }

 private:
  static constexpr int kBuf = History + Heads + 2 * Params::kMaxHalf + 2;

  // sample i back from the newest (0: newest)
  [[nodiscard]] Scalar z_back(int i) const noexcept {
    return buf_[static_cast<std::size_t>((head_ - 1 - i + 2 * kBuf) % kBuf)];
  }
  // features at the sample `back` samples before the newest: differences to that sample
  void features(int back, VecF& x) const noexcept {
    const Scalar z0 = z_back(back);
    for (int j = 1; j < History; ++j) x(j - 1) = z_back(back + j) - z0;
  }
  // the smoothed acceleration at the sample `back + m` before the newest
  [[nodiscard]] Scalar target(int back) const noexcept {
    const int m = p_.smoothing_half_samples;
    std::array<Scalar, 2 * Params::kMaxHalf + 1> z{};
    for (int i = 0; i < 2 * m + 1; ++i) z[static_cast<std::size_t>(i)] = z_back(back + 2 * m - i);
    return acceleration_from_samples(z, m, p_.sample_period_s);
  }

  void restart_history() noexcept {
    n_hist_ = 0;
    head_ = 0;
  }

  void add_grid_sample(Scalar z) noexcept {
    buf_[static_cast<std::size_t>(head_)] = z;
    head_ = (head_ + 1) % kBuf;
    if (n_hist_ < kBuf) ++n_hist_;
    // one training row: features at u = newest - (2m + Heads), and for map k the acceleration at
    // u + m + 1 + k (k = 0..Heads-1), from samples u + 1 + k .. u + 2m + 1 + k: none of them is a
    // feature, so the noise of the features and of the target are independent (overlapping, the
    // fit learnt to reproduce the noise: with 2 cm of noise its error doubled)
    const int m = p_.smoothing_half_samples;
    const int back_u = 2 * m + Heads;
    if (n_hist_ < back_u + History) return;
    VecF x;
    features(back_u, x);
    Eigen::Matrix<Scalar, 1, Heads> y;
    for (int k = 0; k < Heads; ++k) y(k) = target(back_u - (m + 1 + k) - m);
    // an absurd target (a reading far off the deck that got through) is not learnt: one such row
    // would dominate the sums for many memory_s
    if (!x.allFinite() || !y.allFinite() || !(y.cwiseAbs().maxCoeff() <= p_.max_abs_accel_mps2)) return;
    const Scalar lambda = Scalar(std::exp(-p_.sample_period_s / p_.memory_s));
    A_ = lambda * A_ + x * x.transpose();
    B_ = lambda * B_ + x * y;
    fitted_s_ += p_.sample_period_s;
    solve();
  }

  void solve() noexcept {
    const Scalar mean_diag = A_.trace() / Scalar(kFeatures);
    if (!(mean_diag > Scalar(0)) || !std::isfinite(mean_diag)) return;
    MatF M = A_;
    M.diagonal().array() += p_.ridge * mean_diag + std::numeric_limits<Scalar>::min();
    const Eigen::LDLT<MatF> ldlt(M);
    if (ldlt.info() != Eigen::Success) return;
    const MatW W = ldlt.solve(B_);
    if (!W.allFinite()) return;
    W_ = W;
    fitted_ = true;
  }

  Params p_;
  bool config_ok_ = true;
  MatF A_ = MatF::Zero();
  MatW B_ = MatW::Zero();
  MatW W_ = MatW::Zero();
  bool fitted_ = false;
  double fitted_s_ = 0.0;  ///< s of training rows seen (all histories)
  std::array<Scalar, static_cast<std::size_t>(kBuf)> buf_{};
  int head_ = 0;
  int n_hist_ = 0;
  UniformGrid grid_;
};

}  // namespace deckland
