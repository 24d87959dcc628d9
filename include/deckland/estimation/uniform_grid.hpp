// deckland/estimation/uniform_grid.hpp — irregularly stamped samples onto a uniform time grid.
//
// The deck predictors (deck_predictor.hpp, deck_accel_predictor.hpp) learn on
// a uniform grid; their input arrives whenever the range sensor or the camera
// gives a deck height. UniformGrid keeps the stamps: each push() emits every
// grid point between the previous input and this one, by linear
// interpolation, and starts a new history (grid anchored at the input) on the
// first input, after a gap longer than max_gap_s, or when the grid stalls.
// Grid points are t_first + n * period_s (n counted, not accumulated, so no
// round-off drifts the grid).
//
// Units: s. No allocation; noexcept; every push terminates (at most
// 2 * ceil(max_gap_s / period_s) + 2 grid points).
#pragma once

#include <cmath>
#include <limits>

#include "deckland/core/status.hpp"
#include "deckland/core/time.hpp"

namespace deckland {

class UniformGrid {
 public:
  /// period_s > 0 and max_gap_s > period_s, both finite (the owners' Params validate them); an input
  /// z with |z| > max_abs_value is refused (OutOfRange).
  UniformGrid(double period_s, double max_gap_s,
              double max_abs_value = std::numeric_limits<double>::infinity()) noexcept
      : period_s_(period_s), max_gap_s_(max_gap_s), max_abs_value_(max_abs_value) {}

  /// Forgets the stamps: the next push starts a history.
  void reset() noexcept { t_last_in_ = std::numeric_limits<double>::quiet_NaN(); }

  /// One input z at t. on_start(z) is called when a new history starts on this input (then
  /// on_sample(z) for its first grid point, at t); on_sample(z_g) for every grid point, with
  /// newest_s() already its time. Returns, in this order of checks, TimeNonFinite, NonFinite (z),
  /// OutOfRange (|z| > max_abs_value), TimeOutOfOrder, TimeRepeated, InvalidArgument (a stamp so
  /// large that the grid cannot advance at it: t + period_s == t in double) — nothing changed,
  /// nothing called — or TimeGap (a history restarted after a gap or a stall) or Ok.
  template <typename Scalar, typename OnStart, typename OnSample>
  [[nodiscard]] Status push(TimeS t, Scalar z, OnStart&& on_start, OnSample&& on_sample) noexcept {
    if (!std::isfinite(t)) return Status::TimeNonFinite;
    if (!std::isfinite(z)) return Status::NonFinite;
    if (!(std::abs(double(z)) <= max_abs_value_)) return Status::OutOfRange;
    const Status order = check_stamp_order(t, t_last_in_);
    if (order != Status::Ok) return order;
    Status result = Status::Ok;
    if (std::isnan(t_last_in_) || t - t_last_in_ > max_gap_s_) {
      if (!std::isnan(t_last_in_)) result = Status::TimeGap;
      start(t, z, on_start, on_sample);
    } else {
      if (!(grid_time(n_grid_ + 1.0) > t_next_)) return Status::InvalidArgument;
      const int max_steps = 2 * static_cast<int>(std::ceil(max_gap_s_ / period_s_)) + 2;
      int steps = 0;
      while (t_next_ <= t && steps < max_steps) {
        const Scalar u = Scalar((t_next_ - t_last_in_) / (t - t_last_in_));
        const Scalar z_last = Scalar(z_last_in_);  // exact: it was a Scalar
        t_newest_ = t_next_;
        on_sample(Scalar(z_last + u * (z - z_last)));
        n_grid_ += 1.0;
        t_next_ = grid_time(n_grid_);
        ++steps;
      }
      if (t_next_ <= t) {  // the bound was reached: the grid stalled at a huge stamp
        start(t, z, on_start, on_sample);
        result = Status::TimeGap;
      }
    }
    t_last_in_ = t;
    z_last_in_ = double(z);
    return result;
  }

  /// Time of the newest grid point (s); meaningful once a history has started.
  [[nodiscard]] TimeS newest_s() const noexcept { return t_newest_; }
  /// Time of the current history's first input (s).
  [[nodiscard]] TimeS first_s() const noexcept { return t_first_; }
  /// Time of the last accepted input (s); NaN before any.
  [[nodiscard]] TimeS last_input_s() const noexcept { return t_last_in_; }
  [[nodiscard]] double period_s() const noexcept { return period_s_; }

 private:
  template <typename Scalar, typename OnStart, typename OnSample>
  void start(TimeS t, Scalar z, OnStart& on_start, OnSample& on_sample) noexcept {
    t_first_ = t;
    t_newest_ = t;
    on_start(z);
    on_sample(z);
    n_grid_ = 1.0;
    t_next_ = grid_time(n_grid_);
  }
  [[nodiscard]] double grid_time(double n) const noexcept { return t_first_ + n * period_s_; }

  double period_s_;
  double max_gap_s_;
  double max_abs_value_;
  double t_first_ = 0.0;
  double t_newest_ = 0.0;
  double t_next_ = 0.0;  ///< time of the next grid point, grid_time(n_grid_)
  double n_grid_ = 0.0;  ///< index of the next grid point in the current history
  double t_last_in_ = std::numeric_limits<double>::quiet_NaN();
  double z_last_in_ = 0.0;
};

}  // namespace deckland
