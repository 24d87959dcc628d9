#!/usr/bin/env python3
"""Figures of one simulated landing (the paper's Section 5.1), from deckland-sim's CSV.

usage: /usr/bin/python3 plot_landing.py LANDING.csv OUT.png

Panels: bird's-eye trajectories of vehicle and pad; altitude with setpoint and
deck; horizontal velocities and vertical velocity with setpoints; the state
timeline. Run with Debian's python3 (python3-matplotlib).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STATES = ["Rendezvous", "Initialization", "Searching", "Tracking", "Hovering", "Descending",
          "Ascending", "Compensation", "Landing", "Landed", "Aborted"]


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"plot_landing.py: {path} has no rows")

    def col(name):
        out = []
        for r in rows:
            v = r[name]
            out.append(float(v) if v not in ("", "null", "nan") else float("nan"))
        return out
    # text columns (state, backoff_reason) stay text
    text = {"state", "backoff_reason"}
    data = {k: col(k) for k in rows[0] if k not in text}
    for k in text & set(rows[0]):
        data[k] = [r[k] for r in rows]
    return data


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    d = load(sys.argv[1])
    t = d["t"]
    fig, ax = plt.subplots(2, 2, figsize=(13, 9))

    a = ax[0][0]
    a.plot(d["uav_e"], d["uav_n"], label="vehicle", lw=1)
    a.plot(d["deck_e"], d["deck_n"], label="pad centre", lw=1.5)
    a.plot(d["uav_e"][-1], d["uav_n"][-1], "kx", ms=8, label="end")
    a.set_xlabel("east (m)")
    a.set_ylabel("north (m)")
    a.set_title("bird's-eye view (NED)")
    a.axis("equal")
    a.legend(loc="best")
    a.grid(alpha=0.3)

    a = ax[0][1]
    a.plot(t, [-v for v in d["uav_d"]], label="vehicle altitude", lw=1)
    a.plot(t, [-v for v in d["sp_d"]], label="setpoint", lw=0.8, ls="--")
    a.plot(t, [-v for v in d["deck_d"]], label="deck (pad centre)", lw=1)
    a.set_xlabel("t (s)")
    a.set_ylabel("altitude = -down (m)")
    a.set_title("altitude")
    a.legend(loc="best")
    a.grid(alpha=0.3)
    lo = min(min(-v for v in d["deck_d"]) - 0.5, 0)
    a.set_ylim(bottom=lo)

    a = ax[1][0]
    a.plot(t, d["uav_vn"], label="v north", lw=1)
    a.plot(t, d["sp_vn"], label="v north feed-forward", lw=0.7, ls="--")
    a.plot(t, d["uav_ve"], label="v east", lw=1)
    a.plot(t, d["sp_ve"], label="v east feed-forward", lw=0.7, ls="--")
    a.plot(t, d["uav_vd"], label="v down", lw=1)
    a.plot(t, d["deck_vd"], label="deck v down", lw=0.8)
    a.set_xlabel("t (s)")
    a.set_ylabel("m/s")
    a.set_title("velocities (NED)")
    a.legend(loc="best", fontsize=8, ncol=2)
    a.grid(alpha=0.3)

    a = ax[1][1]
    idx = [STATES.index(s) if s in STATES else -1 for s in d["state"]]
    a.step(t, idx, where="post")
    a.set_yticks(range(len(STATES)))
    a.set_yticklabels(STATES)
    a.set_xlabel("t (s)")
    a.set_title("landing state machine")
    a.grid(alpha=0.3)

    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
