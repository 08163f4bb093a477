#!/usr/bin/env python3
"""Plot the localisation analysis of a triaxial run (localisation.csv of `dempnm localisation`,
run at the end of every `dempnm triaxial`): localisation.png.

Left: the band contrast of each strain interval (the largest mean local shear strain of a
window of planes, over the specimen's mean) against the largest contrast of the shuffled fields
(what noise alone reaches) and the threshold of a pattern. Right: the mean local shear and
volumetric strain inside and outside that window.

Usage: /usr/bin/python3 tools/plot/plot_localisation.py localisation.csv OUT_DIR
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

THRESHOLD = 1.5  # lab::BandParams::contrast_threshold


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = list(csv.DictReader(open(sys.argv[1])))
    steps = [r for r in rows if r["kind"] == "interval"]
    if not steps:
        sys.exit(f"{sys.argv[1]}: no interval rows")
    mid = [50 * (float(r["strain_from"]) + float(r["strain_to"])) for r in steps]
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.5))
    a.plot(mid, [float(r["contrast"]) for r in steps], "o-", label="band contrast")
    a.plot(mid, [float(r["noise_max"]) for r in steps], "s--", color="grey",
           label="largest contrast of the shuffled fields")
    a.axhline(THRESHOLD, color="k", lw=0.8, ls=":", label=f"threshold {THRESHOLD}")
    for x, r in zip(mid, steps):
        a.annotate(f"{float(r['dip_deg']):.0f}°", (x, float(r["contrast"])),
                   textcoords="offset points", xytext=(0, 6), ha="center", fontsize=7)
    a.set_xlabel("axial strain eps_a (middle of the interval) [%]")
    a.set_ylabel("mean local eps_q in the band / specimen mean [-]")
    a.set_ylim(bottom=0.9)
    a.grid(True, alpha=0.3)
    a.legend(fontsize=8)
    a.set_title("Band contrast (labels: dip of the band plane)", fontsize=10)
    for key, style, label in [("shear_inside", "o-", "eps_q inside"),
                              ("shear_outside", "o--", "eps_q outside"),
                              ("volumetric_inside", "s-", "eps_v inside (compression +)"),
                              ("volumetric_outside", "s--", "eps_v outside")]:
        b.plot(mid, [100 * float(r[key]) for r in steps], style, label=label)
    b.axhline(0.0, color="k", lw=0.5)
    b.set_xlabel("axial strain eps_a (middle of the interval) [%]")
    b.set_ylabel("mean local strain of the interval [%]")
    b.grid(True, alpha=0.3)
    b.legend(fontsize=8)
    b.set_title("Inside and outside the band window", fontsize=10)
    whole = [r for r in rows if r["kind"] == "critical"]
    verdict = whole[0]["pattern"] if whole else "?"
    fig.suptitle(f"Localisation (critical-state window: {verdict})")
    fig.tight_layout()
    fig.savefig(os.path.join(sys.argv[2], "localisation.png"), dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
