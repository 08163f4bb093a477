#!/usr/bin/env python3
"""Plot a triaxial test (triaxial.csv of `dempnm triaxial`): q-eps_a and eps_v-eps_a PNGs.

Usage: /usr/bin/python3 tools/plot/plot_triaxial.py triaxial.csv OUT_DIR
"""
import csv
import os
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
    ea = [100 * float(r["axial_strain"]) for r in rows]
    figs = [
        ("q_axial_strain.png", "deviator stress q [kPa]",
         [(float(r["deviator_stress_Pa"]) / 1e3) for r in rows], "Deviator stress"),
        ("volumetric_strain.png", "volumetric strain eps_v [%] (compression +)",
         [100 * float(r["volumetric_strain"]) for r in rows], "Volumetric strain"),
    ]
    for name, label, y, title in figs:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        ax.plot(ea, y, "-", lw=1.5)
        ax.set_xlabel("axial strain eps_a [%]")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        if name.startswith("volumetric"):
            ax.axhline(0.0, color="k", lw=0.5)
        fig.suptitle(f"Triaxial compression: {title}")
        fig.tight_layout()
        fig.savefig(os.path.join(sys.argv[2], name), dpi=120)
        plt.close(fig)


if __name__ == "__main__":
    main()
