#!/usr/bin/env python3
"""Plot an oedometer test (oedometer.csv of `dempnm oedometer`): oedometer.png with the
compression curve (void ratio against the vertical stress, log scale) and K0 against the axial
strain, loading and unloading apart.

Usage: /usr/bin/python3 tools/plot/plot_oedometer.py oedometer.csv OUT_DIR
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

BRANCHES = [(0.0, "loading", "C0", "-"), (1.0, "loading end at rest", "k", "o"),
            (2.0, "unloading", "C3", "--")]


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = list(csv.DictReader(open(sys.argv[1])))
    if not rows:
        sys.exit(f"{sys.argv[1]}: no rows")
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    for code, label, colour, style in BRANCHES:
        sel = [r for r in rows if float(r["branch"]) == code and float(r["vertical_stress_Pa"]) > 0]
        if not sel:
            continue
        sv = [float(r["vertical_stress_Pa"]) / 1e3 for r in sel]
        e = [float(r["void_ratio"]) for r in sel]
        ea = [100 * float(r["axial_strain"]) for r in sel]
        k0 = [float(r["k0"]) for r in sel]
        marker = style if style == "o" else None
        line = "none" if style == "o" else style
        ax1.plot(sv, e, color=colour, ls=line, marker=marker, lw=1.5, label=label)
        ax2.plot(ea, k0, color=colour, ls=line, marker=marker, lw=1.5, label=label)
    ax1.set_xscale("log")
    ax1.set_xlabel("vertical stress sigma_v [kPa] (log scale)")
    ax1.set_ylabel("void ratio e")
    ax1.set_title("Compression curve")
    ax2.set_xlabel("axial strain eps_a [%]")
    ax2.set_ylabel("K0 = sigma_h / sigma_v")
    ax2.set_title("Coefficient of earth pressure at rest")
    for ax in (ax1, ax2):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Oedometer (K0) compression")
    fig.tight_layout()
    fig.savefig(os.path.join(sys.argv[2], "oedometer.png"), dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
