#!/usr/bin/python3
"""How well the controller knows the pad's horizontal motion in Compensation, and what the offset is made of.

usage: /usr/bin/python3 pad_estimate.py LANDING.csv [LANDING.csv ...]

Reads deckland-sim --csv logs (one row per control tick). Over the rows in
Compensation's approach, hold and final descent (comp_phase 0-2, no pad
oracle) where deckland fed a horizontal acceleration forward, it compares that
acceleration (autopilot_an_ff, autopilot_ae_ff, NED m/s^2) with the pad's true
one (deck_vn, deck_ve differentiated over the log's ticks), and prints its rms
error and the lag that fits it best. Over the final descent's rows (comp_phase
2) it splits the horizontal offset of the vehicle from the pad into the error
of the relative position deckland steers by (pad_est - nav against deck -
uav) and what deckland itself still sees (pad_est - nav: the autopilot
trailing its setpoint).

It then asks whether the deck's vertical velocity would say more about the
pad's horizontal acceleration than the fed-forward estimate does (deep-water
waves move a floating hull horizontally in step with its heave: the
acceleration along the wave's travel is about omega times the vertical
velocity). A linear map from 1.2 s of the vertical velocity (13 taps 0.1 s
apart, deck_vd_est: deckland's estimate; deck_vd: the truth) to the
acceleration is fitted in two ways and scored over the final descents:
online, per log, as a controller could (ridge least squares on the rows with
an acceleration fed forward before the final descent, the fed-forward value as
the target, the features delayed by the lag fitted above), alone and averaged
with the fed-forward value; and pooled, an upper bound no controller has (the
true acceleration as the target, fitted on the first half of the logs'
final-descent rows with the fed-forward value among the features, scored on
the second half; the simulator's waves always come from the same side of the
hull). Needs numpy (Debian's python3-numpy, which python3-matplotlib pulls in).
"""
import csv
import sys

import numpy as np


def best_lag(est, true, dt, max_ticks=25):
    """(rms, lag in s) of est(t) against true(t - lag), the lag that fits best (both n x 2)."""
    return min((float(np.sqrt(np.mean(np.sum((est[k:] - true[:len(true) - k]) ** 2, axis=1) / 2))), k * dt)
               for k in range(max_ticks))


def rms2(x):
    """rms per axis of an n x 2 array."""
    return float(np.sqrt(np.mean(np.sum(x ** 2, axis=1) / 2)))


TAPS, TAP_S = 13, 0.1


def taps(x, i, step):
    """x[i], x[i - step], ... (TAPS of them) and a constant 1, or None where the history is short or null."""
    idx = [i - k * step for k in range(TAPS)]
    if idx[-1] < 0 or np.any(np.isnan(x[idx])):
        return None
    return np.append(x[idx], 1.0)


def heave_regression(logs, lag_s, dt):
    """Prints what the deck's vertical velocity adds to the fed-forward acceleration (see the module doc)."""
    step, lag = max(1, round(TAP_S / dt)), round(lag_s / dt)
    for col in ("deck_vd_est", "deck_vd"):
        err = {"fed forward": [], "online map": [], "their mean": []}
        pooled = []
        for log, a_true, ff, phase in logs:
            vz = np.array([float(r[col]) if r[col] not in ("", "null") else np.nan for r in log])
            final = [i for i in range(len(log)) if phase[i] == "2" and not np.isnan(ff[i, 0])]
            rows = [(x, ff[i]) for i in range(final[0] if final else 0)
                    if not np.isnan(ff[i, 0]) and (x := taps(vz, i - lag, step)) is not None]
            for i in final:
                x = taps(vz, i, step)
                if x is not None:
                    pooled.append((np.append(x, ff[i]), a_true[i]))
            if len(rows) < 4 * TAPS or not final:
                continue
            x_fit = np.array([r[0] for r in rows])
            coef = np.linalg.solve(x_fit.T @ x_fit + np.eye(TAPS + 1), x_fit.T @ np.array([r[1] for r in rows]))
            for i in final:
                x = taps(vz, i, step)
                if x is not None:
                    err["fed forward"].append(ff[i] - a_true[i])
                    err["online map"].append(x @ coef - a_true[i])
                    err["their mean"].append(0.5 * (x @ coef + ff[i]) - a_true[i])
        if not err["fed forward"]:
            print(f"{col}: too few rows before the final descents for the online map")
            continue
        text = ", ".join(f"{k} {rms2(np.array(v)):.2f}" for k, v in err.items())
        print(f"the pad acceleration from {col} over {len(err['fed forward'])} final-descent rows, rms error per "
              f"axis (m/s^2): {text}", end="")
        half = len(pooled) // 2
        if half > 4 * TAPS:
            x, y = np.array([p[0] for p in pooled]), np.array([p[1] for p in pooled])
            coef, *_ = np.linalg.lstsq(x[:half], y[:half], rcond=None)
            print(f"; pooled upper bound {rms2(y[half:] - x[half:] @ coef):.2f}", end="")
        print()


def main(paths):
    if not paths:
        sys.exit(__doc__)
    acc, acc_true, est_err, seen = [], [], [], []
    dts, logs = [], []
    for path in paths:
        with open(path, newline="") as f:
            log = list(csv.DictReader(f))
        if not log or "pad_est_n" not in log[0]:
            sys.exit(f"{path}: no pad_est_n column (a log of an older deckland-sim)")
        t = np.array([float(r["t"]) for r in log])
        v = np.array([[float(r["deck_vn"]), float(r["deck_ve"])] for r in log])
        a_true = np.stack([np.gradient(v[:, 0], t), np.gradient(v[:, 1], t)], axis=1)
        dts.append(float(np.median(np.diff(t))))
        ff = np.array([[float(r["autopilot_an_ff"]), float(r["autopilot_ae_ff"])]
                       if "null" not in (r["autopilot_an_ff"], r["autopilot_ae_ff"]) else [np.nan, np.nan]
                       for r in log])
        phase = [r["comp_phase"] if r["state"] == "Compensation" and r["pad_oracle"] == "0" else "" for r in log]
        logs.append((log, a_true, ff, phase))
        for i, r in enumerate(log):
            if r["state"] != "Compensation" or r["comp_phase"] not in ("0", "1", "2") or r["pad_oracle"] != "0":
                continue
            if "null" not in (r["autopilot_an_ff"], r["autopilot_ae_ff"]):
                acc.append([float(r["autopilot_an_ff"]), float(r["autopilot_ae_ff"])])
                acc_true.append(a_true[i])
            if r["comp_phase"] == "2" and "null" not in (r["pad_est_n"], r["pad_est_e"]):
                rel_est = np.array([float(r["pad_est_n"]) - float(r["nav_n"]), float(r["pad_est_e"]) - float(r["nav_e"])])
                rel_true = np.array([float(r["deck_n"]) - float(r["uav_n"]), float(r["deck_e"]) - float(r["uav_e"])])
                est_err.append(rel_est - rel_true)
                seen.append(rel_est)
    if len(acc) < 2:
        sys.exit("no Compensation rows with a horizontal acceleration fed forward in these logs")
    acc, acc_true = np.array(acc), np.array(acc_true)
    dt = float(np.median(dts))
    print(f"{len(paths)} logs, {len(acc)} rows in Compensation with a horizontal acceleration fed forward "
          f"({dt * 1000:.0f} ms apart); the lag is fitted over the rows concatenated")
    rms, lag = best_lag(acc, acc_true, dt)
    print(f"pad acceleration (per axis): true rms {rms2(acc_true):.2f} m/s^2, fed forward rms {rms2(acc):.2f}, rms "
          f"error {rms2(acc - acc_true):.2f} m/s^2; best fit {lag:.2f} s behind (rms {rms:.2f})")
    if est_err:
        e, s = np.array(est_err), np.array(seen)
        print(f"final descent ({len(e)} rows), horizontal distance vehicle to pad centre: the relative position "
              f"deckland steers by is off by {np.sqrt(np.mean(np.sum(e ** 2, axis=1))):.3f} m rms; the distance it "
              f"sees itself (the autopilot trailing its setpoint) is {np.sqrt(np.mean(np.sum(s ** 2, axis=1))):.3f} m rms")
    heave_regression(logs, lag, dt)


if __name__ == "__main__":
    main(sys.argv[1:])
