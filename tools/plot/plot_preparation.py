#!/usr/bin/env python3
"""Plot the specimen preparation curve (curves/preparation.csv of `dempnm prepare`) to a PNG.

Usage: /usr/bin/python3 tools/plot/plot_preparation.py preparation.csv out.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = list(csv.DictReader(open(sys.argv[1])))
    if not rows:
        sys.exit(f"{sys.argv[1]}: no rows")
    t = [float(r["time_s"]) * 1e3 for r in rows]
    fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    ax[0].plot(t, [float(r["axial_stress_Pa"]) / 1e3 for r in rows], label="axial (top platen)")
    ax[0].plot(t, [float(r["radial_stress_Pa"]) / 1e3 for r in rows], label="radial (mould)")
    ax[0].set_ylabel("stress [kPa]")
    ax[0].legend()
    ax[1].plot(t, [float(r["void_ratio"]) for r in rows])
    ax[1].set_ylabel("void ratio e")
    ax[1].set_ylim(bottom=0.4, top=min(2.0, max(float(r["void_ratio"]) for r in rows) + 0.05))
    ax[2].semilogy(t, [max(float(r["unbalanced_force_ratio"]), 1e-8) for r in rows], label="UFR")
    ax2 = ax[2].twinx()
    ax2.plot(t, [float(r["friction"]) for r in rows], "k--", label="friction")
    ax2.set_ylabel("friction μ")
    ax[2].set_ylabel("unbalanced force ratio")
    ax[2].set_xlabel("time [ms] (settling, compression, relaxation)")
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.suptitle("Specimen preparation")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)


if __name__ == "__main__":
    main()
