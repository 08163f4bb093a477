#!/usr/bin/python3
"""Plot soil-water retention curves written by `dempnm swrc` (swrc.csv) to PNG.

Usage: /usr/bin/python3 tools/plot/plot_swrc.py RUN_DIR_OR_CSV [MORE ...] [-o swrc.png]
                                                [--linear] [--all-pores]

Each argument is a run folder (its swrc.csv and summary.json are read) or a swrc.csv file. The
drying branch is drawn as a staircase for event-driven runs (many points) and with markers for
pressure steps; wetting branches dashed. When a summary.json is found, the air-entry and residual
suctions of the tangent construction and the van Genuchten fit are drawn too.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import FuncFormatter  # noqa: E402


def read_curve(path):
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            rows.append(r)
    return rows


def van_genuchten(s, alpha, n, residual):
    m = 1.0 - 1.0 / n
    return residual + (1.0 - residual) * (1.0 + (alpha * s) ** n) ** (-m)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("inputs", nargs="+", help="run folders or swrc.csv files")
    ap.add_argument("-o", "--output", default="swrc.png", help="PNG file to write")
    ap.add_argument("--linear", action="store_true", help="linear suction axis")
    ap.add_argument("--all-pores", action="store_true",
                    help="plot degree_of_saturation_all_pores (boundary pores included)")
    args = ap.parse_args()

    column = "degree_of_saturation_all_pores" if args.all_pores else "degree_of_saturation"
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for k, item in enumerate(args.inputs):
        csv_path = os.path.join(item, "swrc.csv") if os.path.isdir(item) else item
        folder = os.path.dirname(csv_path)
        rows = read_curve(csv_path)
        label = os.path.basename(os.path.normpath(folder)) or csv_path
        color = "C%d" % k
        for branch, style in (("drying", "-"), ("wetting", "--")):
            pts = [(float(r["suction_Pa"]) / 1e3, float(r[column])) for r in rows
                   if r["branch"] == branch and (args.linear or float(r["suction_Pa"]) > 0)]
            if not pts:
                continue
            s, sr = zip(*pts)
            staircase = len(pts) > 60
            if staircase:
                ax.step(s, sr, where="post" if branch == "drying" else "pre", ls=style, color=color,
                        label="%s, %s" % (label, branch))
            else:
                ax.plot(s, sr, ls=style, marker="o", ms=4, color=color,
                        label="%s, %s" % (label, branch))
        summary_path = os.path.join(folder, "summary.json")
        if os.path.exists(summary_path) and not args.all_pores:
            with open(summary_path) as f:
                d = json.load(f).get("drying", {})
            vg = d.get("van_genuchten", {})
            if vg.get("alpha_per_Pa") and vg.get("n", 0) > 1:
                smin = min(float(r["suction_Pa"]) for r in rows if float(r["suction_Pa"]) > 0)
                smax = max(float(r["suction_Pa"]) for r in rows)
                xs = [smin * (smax / smin) ** (i / 199.0) for i in range(200)]
                ax.plot([x / 1e3 for x in xs],
                        [van_genuchten(x, vg["alpha_per_Pa"], vg["n"], vg["residual_saturation"])
                         for x in xs], ":", color=color, lw=1,
                        label="van Genuchten (R² = %.3f)" % vg.get("r_squared", float("nan")))
            for key, name in (("air_entry_suction_Pa", "air entry"),
                              ("residual_suction_Pa", "residual")):
                v = d.get(key)
                if v is not None and math.isfinite(v):
                    ax.axvline(v / 1e3, color=color, lw=0.8, alpha=0.6)
                    ax.text(v / 1e3, 1.02, " %s %.3g kPa" % (name, v / 1e3), color=color,
                            rotation=90, va="bottom", ha="center", fontsize=7)
    if not args.linear:
        ax.set_xscale("log")
        plain = FuncFormatter(lambda x, _: "%g" % x)
        ax.xaxis.set_major_formatter(plain)
        ax.xaxis.set_minor_formatter(FuncFormatter(
            lambda x, _: "%g" % x if ("%.0e" % x)[0] in "25" else ""))
    ax.set_xlabel("suction s = u_a − u_w [kPa]")
    ax.set_ylabel("degree of saturation S_r [-]")
    ax.set_ylim(0.0, 1.05)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(args.output, dpi=150)
    print(args.output)


if __name__ == "__main__":
    sys.exit(main())
