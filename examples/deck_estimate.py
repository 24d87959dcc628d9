#!/usr/bin/python3
"""How well the controller knows the deck's vertical motion in Compensation.

usage: /usr/bin/python3 deck_estimate.py LANDING.csv [LANDING.csv ...]

Reads deckland-sim --csv logs (one row per control tick) and compares, over the
rows in Compensation's approach, hold and final descent (comp_phase 0-2, no
blind hold, no deck oracle) whose last ultrasonic reading lies beyond the
sensor's 0.2 m dead zone (the range sensor measuring), the deck velocity the
controller estimated
(deck_vd_est, NED down, m/s) with the true one (deck_vd), and the vertical
acceleration it fed forward to the autopilot (autopilot_ad_ff, m/s^2) with the
true deck acceleration (deck_vd differentiated over the log's ticks). Prints
the rms errors and the lag that fits each estimate best. Needs numpy (Debian's
python3-numpy, which python3-matplotlib pulls in).
"""
import csv
import sys

import numpy as np

DEAD_ZONE_M = 0.2  # sim::UltrasonicParams::dead_zone_m: a reading of exactly this is "closer than that"


def best_lag(est, true, dt, max_ticks=25):
    """(rms, lag in s) of est(t) against true(t - lag), the lag that fits best."""
    return min((float(np.sqrt(np.mean((est[k:] - true[:len(true) - k]) ** 2))), k * dt) for k in range(max_ticks))


def main(paths):
    if not paths:
        sys.exit(__doc__)
    rows = {"a": [], "a_true": [], "v": [], "v_true": []}
    dts = []
    for path in paths:
        with open(path, newline="") as f:
            log = list(csv.DictReader(f))
        t = np.array([float(r["t"]) for r in log])
        vd = np.array([float(r["deck_vd"]) for r in log])
        a_true = np.gradient(vd, t)
        dts.append(float(np.median(np.diff(t))))
        for i, r in enumerate(log):
            if (r["state"] != "Compensation" or r["comp_phase"] not in ("0", "1", "2") or r["blind_hold"] != "0"
                    or r["deck_oracle"] != "0" or "null" in (r["autopilot_ad_ff"], r["deck_vd_est"], r["range_m"])
                    or not float(r["range_m"]) > DEAD_ZONE_M):
                continue
            rows["a"].append(float(r["autopilot_ad_ff"]))
            rows["a_true"].append(a_true[i])
            rows["v"].append(float(r["deck_vd_est"]))
            rows["v_true"].append(vd[i])
    a, a_true, v, v_true = (np.array(rows[k]) for k in ("a", "a_true", "v", "v_true"))
    if len(a) < 2:
        sys.exit("no Compensation rows in these logs")
    dt = float(np.median(dts))
    print(f"{len(paths)} logs, {len(a)} rows in Compensation with the range sensor measuring ({dt * 1000:.0f} ms "
          "apart); the lags are fitted over the rows concatenated")
    rms, lag = best_lag(v, v_true, dt)
    print(f"deck velocity: true sd {v_true.std():.2f} m/s, estimate's rms error {np.sqrt(np.mean((v - v_true) ** 2)):.3f}"
          f" m/s; best fit {lag:.2f} s behind (rms {rms:.3f})")
    rms, lag = best_lag(a, a_true, dt)
    print(f"deck acceleration: true sd {a_true.std():.2f} m/s^2, fed forward sd {a.std():.2f}, rms error "
          f"{np.sqrt(np.mean((a - a_true) ** 2)):.2f} m/s^2, correlation {np.corrcoef(a, a_true)[0, 1]:.2f}; best fit "
          f"{lag:.2f} s behind (rms {rms:.2f})")


if __name__ == "__main__":
    main(sys.argv[1:])
