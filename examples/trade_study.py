#!/usr/bin/env python3
"""The seed's schedule question (McLean & Cicolani 1965): when should the final midcourse
correction be made? Case 1b of configs/mclean1966.yaml with the final correction
(schedule.corrections[2].time_h) from 40 to 52 h after injection, every 2 h: total RMS
velocity correction (FLS and FTA, m/s) and RMS vacuum perigee-altitude error (km, the entry
Monte Carlo of seed App. D), as a DataFrame on stdout and a two-panel PNG.

    PYTHONPATH=build/python /usr/bin/python3 examples/trade_study.py [trade_study.png]
        [--set KEY=VALUE ...]
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

import lincov  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
KEY = "schedule.corrections[2].time_h"
TIMES_H = "40:52:2"  # START:STOP:STEP, hours after injection, STOP included


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("png", nargs="?", default="trade_study.png", help="figure to write")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="config override, as lincov run --set (e.g. entry.samples=200)")
    args = ap.parse_args()
    cfg = lincov.load(ROOT / "configs" / "mclean1966.yaml", set=args.set)
    df = lincov.sweep(cfg, vary={KEY: TIMES_H}, case="1b")
    table = df[[KEY, "fls_total_rms_mps", "fta_total_rms_mps", "fls_perigee_altitude_rms_km",
                "fta_perigee_altitude_rms_km"]].rename(columns={KEY: "final_correction_h"})
    print(table.to_string(index=False))

    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(6, 6))
    for law in ("fls", "fta"):
        ax1.plot(table.final_correction_h, table[f"{law}_total_rms_mps"], "o-", label=law.upper())
        ax2.plot(table.final_correction_h, table[f"{law}_perigee_altitude_rms_km"], "o-",
                 label=law.upper())
    ax1.set_ylabel("total RMS ΔV, m/s")
    ax2.set_ylabel("RMS perigee altitude error, km")
    ax2.set_xlabel("final correction, h after injection")
    ax1.set_title("Case 1b: time of the final correction")
    ax1.legend()
    ax1.grid(True)
    ax2.grid(True)
    fig.tight_layout()
    fig.savefig(args.png, dpi=100)
    print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
