#!/usr/bin/env python3
"""Compare two circumlunar reports (lincov run configs/levine1963.yaml -o DIR) of the same config.

Usage: compare_circumlunar_results.py [--linear-moves] BEFORE_DIR AFTER_DIR

A change that only alters the integration's bits (a speed-up: issue 15) must leave
  * every linear figure unchanged to the printed digits: every cell of tables.md that is not a
    Monte Carlo column is identical, and every paragraph line is identical;
  * every Monte Carlo figure inside its 95 % interval of the BEFORE run:
      - RMS corrections and the RMS of the run totals: the report's own interval (results.json
        corrections_rms_mc_ci95_mph, tables.md "MC 95% lo/hi");
      - terminal RMS: tables.md's "MC 95% lo/hi" of the row;
      - terminal means: mean +- 1.96 s / sqrt(n), s^2 = rms^2 - mean^2 (the sample standard
        deviation from the report's own RMS and mean);
      - the sum of the RMS corrections: [sum of the lower bounds, sum of the upper bounds];
      - P(position) at point 3 (the rule): p +- 1.96 sqrt(p (1 - p) / n);
      - the geometry study's MC RMS: its results.json mc_ci95_mph, and MC / linear the same
        interval over the linear RMS.
Prints every Monte Carlo figure's relative change and exits 1 if any check fails.

--linear-moves: for a change that moves the reference within its convergence tolerance (the
targeting's start or Jacobian, issue 15), a linear cell that differs is reported as "moved" with
its change in units of the last printed digit and its relative change instead of failing (a
paragraph line, a table's shape or a geometry point no longer targeted still fail).
"""
import json
import math
import re
import sys
from pathlib import Path

Z95 = 1.959963984540054
TERMINAL_KEYS = [
    "perigee_time_h", "perigee_radius_mi", "radial_velocity_mph", "heading_error_deg",
    "range_to_target_mi", "inclination_deg", "perigee_lat_deg", "perigee_lon_deg", "crossrange_mi",
]


def tables(path):
    """tables.md as a list of (heading, header cells, rows of cells) and the paragraph lines."""
    out, paragraphs, heading = [], [], ""
    lines = Path(path).read_text().splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("###"):
            heading = line
        if line.startswith("|"):
            block = []
            while i < len(lines) and lines[i].startswith("|"):
                # Cells between unescaped pipes (a cell may hold "\|").
                cells = re.split(r"(?<!\\)\|", lines[i].strip())[1:-1]
                block.append([c.strip() for c in cells])
                i += 1
            header = block[0]
            rows = [r for r in block[1:] if not all(set(c) <= set(":- ") for c in r)]
            out.append((heading, header, rows))
            continue
        paragraphs.append(line)
        i += 1
    return out, paragraphs


def is_mc_column(heading, header, rows, col):
    if header[col].startswith("MC"):
        return True
    # The geometry table: a group header row names the columns "MC RMS" and "MC / linear".
    if "alpha0" in heading:
        groups = header
        label = ""
        for c in range(col + 1):
            if groups[c]:
                label = groups[c]
        return label.startswith("MC")
    # The rule table's "as flown (Monte Carlo)" row is all Monte Carlo.
    return False


class Checker:
    def __init__(self):
        self.failures = 0
        self.worst = 0.0

    def check(self, name, before, after, lo, hi):
        rel = abs(after - before) / max(abs(before), 1e-300)
        self.worst = max(self.worst, rel)
        ok = lo <= after <= hi
        if not ok:
            self.failures += 1
        print(f"{'ok  ' if ok else 'FAIL'} {name}: before {before:.6g} after {after:.6g} "
              f"(rel. change {rel:.1e}) interval [{lo:.6g}, {hi:.6g}]")


def last_digit_change(before, after):
    """(units of the last printed digit, relative change) of two numeric cells, else None."""
    try:
        x, y = float(before), float(after)
    except ValueError:
        return None
    decimals = len(before.split(".")[1]) if "." in before else 0
    return round(abs(y - x) * 10 ** decimals), abs(y - x) / max(abs(x), 1e-300)


def main():
    args = sys.argv[1:]
    linear_moves = "--linear-moves" in args
    args = [x for x in args if x != "--linear-moves"]
    if len(args) != 2:
        print(__doc__)
        return 2
    before_dir, after_dir = Path(args[0]), Path(args[1])
    b = json.loads((before_dir / "results.json").read_text())
    a = json.loads((after_dir / "results.json").read_text())
    tb, pb = tables(before_dir / "tables.md")
    ta, pa = tables(after_dir / "tables.md")
    ck = Checker()

    # Linear figures (and every printed line outside the Monte Carlo columns): identical.
    linear_diffs = 0
    moved = 0
    if pb != pa:
        for x, y in zip(pb, pa):
            if x != y:
                print(f"FAIL paragraph differs:\n  before: {x}\n  after:  {y}")
                linear_diffs += 1
    if len(tb) != len(ta):
        print("FAIL different number of tables")
        linear_diffs += 1
    for (hb, headb, rowsb), (_, _, rowsa) in zip(tb, ta):
        for rb, ra in zip(rowsb, rowsa):
            mc_row = rb and "Monte Carlo" in rb[0]
            for col, (cb, ca) in enumerate(zip(rb, ra)):
                if cb == ca or mc_row or is_mc_column(hb, headb, rowsb, col):
                    continue
                change = last_digit_change(cb, ca)
                if linear_moves:
                    how = (f" ({change[0]} in the last printed digit, rel. change {change[1]:.1e})"
                           if change else "")
                    print(f"moved linear cell in {hb} row '{rb[0]}' column '{headb[col]}': "
                          f"{cb} -> {ca}{how}")
                    moved += 1
                    continue
                print(f"FAIL linear cell differs in {hb} row '{rb[0]}' column '{headb[col]}': "
                      f"{cb} -> {ca}")
                linear_diffs += 1
    ck.failures += linear_diffs
    if linear_diffs:
        verdict = "DIFFER"
    elif moved:
        verdict = f"{moved} cells moved (listed above), the rest identical to the printed digits"
    else:
        verdict = "identical to the printed digits"
    print(f"linear figures: {verdict}")

    # Monte Carlo figures.
    terminal_tables = [t for t in tb if t[1] and t[1][0] == "Quantity" and "MC 95% lo" in t[1]]
    correction_tables = [t for t in tb if t[1] and t[1][0] == "Point" and "MC RMS (mph)" in t[1]]
    for p_index, (pbef, paft) in enumerate(zip(b["procedures"], a["procedures"])):
        pid = pbef["id"]
        n = pbef["mc_samples"] - pbef["mc_failed"]
        if pbef["mc_failed"] != paft["mc_failed"]:
            print(f"note procedure {pid}: failed samples {pbef['mc_failed']} -> {paft['mc_failed']}")
        for k, (vb, va) in enumerate(zip(pbef["corrections_rms_mc_mph"],
                                         paft["corrections_rms_mc_mph"])):
            lo, hi = pbef["corrections_rms_mc_ci95_mph"][k]
            ck.check(f"procedure {pid} RMS correction {k + 1}", vb, va, lo, hi)
        lo = sum(c[0] for c in pbef["corrections_rms_mc_ci95_mph"])
        hi = sum(c[1] for c in pbef["corrections_rms_mc_ci95_mph"])
        ck.check(f"procedure {pid} sum of RMS corrections", pbef["total_rms_mc_mph"],
                 paft["total_rms_mc_mph"], lo, hi)
        _, head, rows = correction_tables[p_index]
        per_run = [r for r in rows if r[0] == "Total per run"][0]
        lo, hi = (float(per_run[head.index(c)]) for c in ("MC 95% lo (mph)", "MC 95% hi (mph)"))
        ck.check(f"procedure {pid} RMS of run totals", pbef["total_mc_rms_of_sum_mph"],
                 paft["total_mc_rms_of_sum_mph"], lo, hi)
        _, head, rows = terminal_tables[p_index]
        for q, key in enumerate(TERMINAL_KEYS):
            row = rows[q]
            lo, hi = float(row[head.index("MC 95% lo")]), float(row[head.index("MC 95% hi")])
            rms_b, rms_a = pbef["terminal"][key + "_mc"], paft["terminal"][key + "_mc"]
            ck.check(f"procedure {pid} terminal RMS {key}", rms_b, rms_a, lo, hi)
            mean_b, mean_a = pbef["terminal_mean"][key + "_mc"], paft["terminal_mean"][key + "_mc"]
            half = Z95 * math.sqrt(max(rms_b ** 2 - mean_b ** 2, 0.0) / n)
            ck.check(f"procedure {pid} terminal mean {key}", mean_b, mean_a, mean_b - half,
                     mean_b + half)
    p = b["rule"]["p_position_mc"]
    n = next(x["mc_samples"] for x in b["procedures"] if x["id"] == "rule")
    half = Z95 * math.sqrt(p * (1.0 - p) / n)
    ck.check("rule P(position) at point 3", p, a["rule"]["p_position_mc"], p - half, p + half)
    for gb, ga in zip(b.get("geometry_study", {}).get("points", []),
                      a.get("geometry_study", {}).get("points", [])):
        if not gb["ok"]:
            continue
        name = f"geometry alpha0 {gb['alpha0_deg']:.1f} deg"
        if not ga["ok"]:
            print(f"FAIL {name}: no longer targeted")
            ck.failures += 1
            continue
        if gb["linear_rms_mph"] != ga["linear_rms_mph"]:
            rel = max(abs(x - y) / abs(x) for x, y in zip(gb["linear_rms_mph"], ga["linear_rms_mph"]))
            print(f"note {name}: linear RMS rel. change {rel:.1e} (printed digits checked above)")
        for k in range(3):
            lo, hi = gb["mc_ci95_mph"][k]
            ck.check(f"{name} MC RMS {k + 4}", gb["mc_rms_mph"][k], ga["mc_rms_mph"][k], lo, hi)
            lin = gb["linear_rms_mph"][k]
            ck.check(f"{name} MC / linear {k + 4}", gb["mc_over_linear"][k],
                     ga["mc_over_linear"][k], lo / lin, hi / lin)
    print(f"largest relative change of a Monte Carlo figure: {ck.worst:.2e}")
    print("PASS" if ck.failures == 0 else f"{ck.failures} FAILED")
    return 0 if ck.failures == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
