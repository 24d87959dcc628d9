// deckland/estimation/deck_predictor.hpp — the deck's heave, a second or two ahead.
//
// Beyond the paper: the heave of a small vessel is the sea's elevation
// filtered by its hull, a random but strongly correlated signal. This
// predictor learns it online as an autoregressive model and extrapolates it,
// so the controller can feed the deck's coming motion forward and time the
// touchdown at a quiet moment (near a crest or a trough, where the deck's
// vertical speed passes through zero).
//
// Method: the deck's vertical position (NED z, m) from any source and at any
// rate is resampled on a uniform grid (`sample_period_s`, by linear
// interpolation between consecutive inputs); a slow exponential mean
// (`mean_time_constant_s`) is removed (it absorbs the deck's mean height and
// the slowly wandering altitude error of the vehicle's own estimate); an AR
// model of order `Order` on the residual is fitted by recursive least squares
// with exponential forgetting; prediction iterates the model. Its own 1-s
// prediction error is tracked online (`rmse_1s_m`) so a host can tell how
// much to trust it.
//
// Units: s, m, m/s. No allocation; noexcept; fixed capacity.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include "deckland/core/covariance.hpp"
#include "deckland/core/status.hpp"
#include "deckland/core/time.hpp"
#include "deckland/core/types.hpp"
#include "deckland/estimation/uniform_grid.hpp"

namespace deckland {

template <typename Scalar_ = double>
struct DeckPredictorParams {
  using Scalar = Scalar_;
  double sample_period_s = 0.1;        ///< s, grid of the AR model (10 Hz); 1e-3..1
  double mean_time_constant_s = 30.0;  ///< s, the slow mean removed before the AR fit
  Scalar forgetting = Scalar(0.9995);  ///< RLS forgetting factor per sample (0.9995: ~200 s memory at 10 Hz)
  Scalar initial_p = Scalar(100);      ///< RLS initial covariance (identity times this)
  double max_gap_s = 1.0;              ///< s, longer without input: the model keeps its coefficients, history
                                       ///< restarts; at most 60 s and 1e4 grid periods (bounds one push's work)
  double warmup_s = 15.0;              ///< s of continuous input before predictions count as healthy
  double max_horizon_s = 3.0;          ///< s, longest prediction

  [[nodiscard]] const char* validate() const noexcept {
    if (!(std::isfinite(sample_period_s) && sample_period_s >= 1e-3 && sample_period_s <= 1.0)) return "sample_period_s";
    if (!(std::isfinite(mean_time_constant_s) && mean_time_constant_s > sample_period_s)) return "mean_time_constant_s";
    if (!(std::isfinite(forgetting) && forgetting > Scalar(0.9) && forgetting <= Scalar(1))) return "forgetting";
    if (!(std::isfinite(initial_p) && initial_p > Scalar(0))) return "initial_p";
    // bounded so that one push() emits at most ~2e4 grid samples (an unbounded gap overflowed the
    // step count: found by tests/fuzz)
    if (!(std::isfinite(max_gap_s) && max_gap_s > sample_period_s && max_gap_s <= 60.0 &&
          max_gap_s <= 1e4 * sample_period_s))
      return "max_gap_s";
    if (!(std::isfinite(warmup_s) && warmup_s >= 0.0)) return "warmup_s";
    if (!(std::isfinite(max_horizon_s) && max_horizon_s > 0.0 && max_horizon_s <= 10.0)) return "max_horizon_s";
    return nullptr;
  }
};

template <typename Scalar_ = double, int Order_ = 24>
class DeckPredictor {
 public:
  using Scalar = Scalar_;
  static constexpr int Order = Order_;
  using Params = DeckPredictorParams<Scalar>;
  using VecN = Eigen::Matrix<Scalar, Order, 1>;
  using MatN = Eigen::Matrix<Scalar, Order, Order>;
  static_assert(Order >= 2 && Order <= 64, "AR order between 2 and 64");
  /// m: the largest |deck z| push() accepts (OutOfRange beyond).
  static constexpr Scalar kMaxAbsZ_m = Scalar(1e4);

  /// Params that fail validate() are kept aside (config_ok() false): every
  /// push() then answers InvalidParams and nothing is ever learnt; predict()
  /// answers NotInitialized with zeros, and the other queries are finite
  /// (internally the defaults stand in, so no invalid value is ever used).
  explicit DeckPredictor(const Params& p = {}) noexcept
      : p_(p.validate() == nullptr ? p : Params{}),
        config_ok_(p.validate() == nullptr),
        grid_(p_.sample_period_s, p_.max_gap_s, double(kMaxAbsZ_m)) {
    reset();
  }

  [[nodiscard]] bool config_ok() const noexcept { return config_ok_; }

  void reset() noexcept {
    coeff_.setZero();
    P_ = MatN::Identity() * p_.initial_p;
    restart_history();
    grid_.reset();
    err_sq_ = Scalar(0);
    err_n_ = 0;
    var_ = Scalar(0);
  }

  /// Adds one measurement of the deck's vertical position (NED z, m) at t.
  /// Returns InvalidParams (see config_ok()), TimeNonFinite, NonFinite,
  /// TimeOutOfOrder, TimeRepeated, InvalidArgument (ignored inputs: nothing
  /// changed), OutOfRange (|z_m| > kMaxAbsZ_m, nothing changed), TimeGap
  /// (accepted, history restarted) or Ok.
  /// InvalidArgument: a stamp so large that the grid cannot advance at it
  /// (t + sample_period_s == t in double: |t| from about 2^53 *
  /// sample_period_s, ~1e15 s at 0.1 s — a clock in the wrong unit or
  /// origin). The first input of a history is a single sample and is taken;
  /// the next one there is refused. Every push terminates: the grid loop runs
  /// at most 2 * ceil(max_gap_s / sample_period_s) + 2 times (where the grid
  /// advances at all, its step rounded at t is at least half of
  /// sample_period_s); should it stall inside the loop (a stamp crossing a
  /// power of two at that scale), the bound stops it and the history restarts
  /// on the input (TimeGap).
  [[nodiscard]] Status push(TimeS t, Scalar z_m) noexcept {
    if (!config_ok_) return Status::InvalidParams;
    // the grid refuses a non-finite stamp or z, and a deck more than kMaxAbsZ_m from the NED origin,
    // which is no deck: its squares would overflow the RLS and the error statistics (found by
    // tests/fuzz). Nothing changed.
    return grid_.push(
        t, z_m,
        [this](Scalar z) {
          restart_history();
          mean_ = z;
        },
        [this](Scalar z) { add_grid_sample(z); });
  }

  /// Predicted deck position (NED z, m) and vertical velocity (m/s) at time
  /// t, clamped to [newest_sample_s(), newest_sample_s() + max_horizon_s]:
  /// any t at or before the newest grid sample gives that sample (and the
  /// velocity toward the next predicted one), any t beyond the horizon the
  /// horizon's prediction. Before any input both are NaN-free zeros and the
  /// status is NotInitialized; a NaN t is TimeNonFinite with zeros.
  /// The grid points are t_first + n * sample_period_s (n counted, not
  /// accumulated, so no round-off drifts the grid): an input stamped on a
  /// grid point is itself the newest sample.
  [[nodiscard]] Status predict(TimeS t, Scalar& z_m, Scalar& vz_mps) const noexcept {
    z_m = Scalar(0);
    vz_mps = Scalar(0);
    if (n_hist_ == 0) return Status::NotInitialized;
    if (!std::isfinite(t)) return Status::TimeNonFinite;
    const double t0 = grid_.newest_s();
    double ahead = std::clamp(t - t0, 0.0, p_.max_horizon_s);
    const int k = static_cast<int>(std::floor(ahead / p_.sample_period_s));
    const Scalar frac = Scalar(ahead / p_.sample_period_s - k);
    // iterate the AR model k+1 steps on a copy of the history
    std::array<Scalar, Order> h{};
    for (int i = 0; i < Order; ++i) h[static_cast<std::size_t>(i)] = hist(i);
    Scalar y_k = hist(0), y_k1 = hist(0);
    for (int s = 0; s <= k; ++s) {
      Scalar y = Scalar(0);
      if (n_hist_ >= Order) {
        for (int i = 0; i < Order; ++i) y += coeff_(i) * h[static_cast<std::size_t>(i)];
      } else {
        y = h[0];  // not enough history for the model: hold
      }
      for (int i = Order - 1; i > 0; --i) h[static_cast<std::size_t>(i)] = h[static_cast<std::size_t>(i - 1)];
      h[0] = y;
      if (s == k - 1) y_k = y;
      if (s == k) y_k1 = y;
    }
    if (k == 0) y_k = hist(0);
    const Scalar dt = Scalar(p_.sample_period_s);
    z_m = mean_ + y_k + frac * (y_k1 - y_k);
    vz_mps = (y_k1 - y_k) / dt;
    if (!std::isfinite(z_m) || !std::isfinite(vz_mps)) {
      z_m = mean_ + hist(0);
      vz_mps = Scalar(0);
      return Status::NonFinite;
    }
    return Status::Ok;
  }

  /// True once warmup_s of continuous input has been seen and the model is fitted.
  [[nodiscard]] bool healthy() const noexcept {
    return n_hist_ >= Order && (grid_.last_input_s() - grid_.first_s()) >= p_.warmup_s && std::isfinite(rmse_1s_m());
  }
  /// Root-mean-square error of the model's own 1-s predictions so far
  /// (exponentially weighted like the fit), m; NaN before the first check.
  [[nodiscard]] Scalar rmse_1s_m() const noexcept {
    return err_n_ > 0 ? std::sqrt(err_sq_) : std::numeric_limits<Scalar>::quiet_NaN();
  }
  /// Standard deviation of the heave residual (exponentially weighted), m.
  [[nodiscard]] Scalar heave_sd_m() const noexcept { return std::sqrt(var_); }
  [[nodiscard]] const VecN& coefficients() const noexcept { return coeff_; }
  [[nodiscard]] Scalar mean_m() const noexcept { return mean_; }
  /// Time of the newest grid sample (s): the earliest time predict() resolves; NaN before any input.
  [[nodiscard]] TimeS newest_sample_s() const noexcept {
    return n_hist_ == 0 ? std::numeric_limits<double>::quiet_NaN() : grid_.newest_s();
  }

 private:
  // newest residual first
  [[nodiscard]] Scalar hist(int i) const noexcept {
    return hist_[static_cast<std::size_t>((head_ - 1 - i + 2 * kHist) % kHist)];
  }

  void restart_history() noexcept {
    n_hist_ = 0;
    head_ = 0;
    pending_n_ = 0;
  }

  void add_grid_sample(Scalar z) noexcept {
    const Scalar alpha = Scalar(p_.sample_period_s / p_.mean_time_constant_s);
    mean_ += alpha * (z - mean_);
    const Scalar y = z - mean_;
    var_ += alpha * (y * y - var_);
    if (n_hist_ >= Order) {
      // RLS update of y = phi^T a, phi = last Order residuals
      VecN phi;
      for (int i = 0; i < Order; ++i) phi(i) = hist(i);
      const Scalar lambda = p_.forgetting;
      const VecN Pphi = P_ * phi;
      const Scalar denom = lambda + phi.dot(Pphi);
      if (std::isfinite(denom) && denom > Scalar(1e-12)) {
        const VecN k = Pphi / denom;
        const Scalar e = y - phi.dot(coeff_);
        coeff_ += k * e;
        P_ = (P_ - k * Pphi.transpose()) / lambda;
        symmetrize(P_);
        // keep P bounded in a calm sea (no excitation would make it grow without limit)
        const Scalar tr = P_.trace();
        if (!(tr < p_.initial_p * Scalar(Order))) P_ *= (p_.initial_p * Scalar(Order)) / tr;
      }
      if (!coeff_.allFinite() || !P_.allFinite()) {
        coeff_.setZero();
        P_ = MatN::Identity() * p_.initial_p;
      }
    }
    check_old_prediction(y);
    hist_[static_cast<std::size_t>(head_)] = y;
    head_ = (head_ + 1) % kHist;
    if (n_hist_ < kHist) ++n_hist_;
    schedule_prediction();
  }

  // Online self-assessment: every sample predicts 1 s ahead; when that time
  // comes the prediction is compared with the sample.
  void schedule_prediction() noexcept {
    if (n_hist_ < Order) return;
    const int steps = static_cast<int>(std::lround(1.0 / p_.sample_period_s));
    if (steps < 1 || steps > kPending) return;
    std::array<Scalar, Order> h{};
    for (int i = 0; i < Order; ++i) h[static_cast<std::size_t>(i)] = hist(i);
    Scalar y = Scalar(0);
    for (int s = 0; s < steps; ++s) {
      y = Scalar(0);
      for (int i = 0; i < Order; ++i) y += coeff_(i) * h[static_cast<std::size_t>(i)];
      for (int i = Order - 1; i > 0; --i) h[static_cast<std::size_t>(i)] = h[static_cast<std::size_t>(i - 1)];
      h[0] = y;
    }
    pending_[static_cast<std::size_t>((pending_head_ + pending_n_) % kPending)] = y;
    if (pending_n_ < kPending) {
      ++pending_n_;
    } else {
      pending_head_ = (pending_head_ + 1) % kPending;
    }
    pending_due_steps_ = steps;
  }
  void check_old_prediction(Scalar y_now) noexcept {
    if (pending_n_ < pending_due_steps_ || pending_due_steps_ == 0) return;
    const Scalar predicted = pending_[static_cast<std::size_t>(pending_head_)];
    pending_head_ = (pending_head_ + 1) % kPending;
    --pending_n_;
    const Scalar e = predicted - y_now;
    const Scalar alpha = Scalar(p_.sample_period_s / p_.mean_time_constant_s);
    err_sq_ = err_n_ == 0 ? e * e : err_sq_ + alpha * (e * e - err_sq_);
    ++err_n_;
  }

  static constexpr int kHist = Order + 1;
  static constexpr int kPending = 64;

  Params p_;
  bool config_ok_ = true;
  VecN coeff_ = VecN::Zero();
  MatN P_ = MatN::Identity();
  std::array<Scalar, static_cast<std::size_t>(kHist)> hist_{};
  int head_ = 0;
  int n_hist_ = 0;
  Scalar mean_ = Scalar(0);
  Scalar var_ = Scalar(0);
  UniformGrid grid_;
  std::array<Scalar, static_cast<std::size_t>(kPending)> pending_{};
  int pending_head_ = 0;
  int pending_n_ = 0;
  int pending_due_steps_ = 0;
  Scalar err_sq_ = Scalar(0);
  long err_n_ = 0;
};

}  // namespace deckland
