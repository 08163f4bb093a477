#!/usr/bin/python3
"""Figures of a `dempnm study` folder, in the style of the paper's Figs. 1-5.

Usage: /usr/bin/python3 tools/plot/plot_study.py STUDY_DIR

Reads STUDY_DIR/swrc/swrc.csv, STUDY_DIR/summary.json and STUDY_DIR/tables/*.csv and writes
STUDY_DIR/plots/: fig1_swrc.png (drying and main wetting, the air-entry suction),
fig2_deviator_stress.png and fig3_volumetric_strain.png (one panel per suction, as the paper),
strength_suction.png (peak and critical q against s, with the q noise, |σ_cap,r| and s·β̄),
fig4_chi_saturation.png (chi from contact stresses against S_r with the chi = S_r line),
fig5_chi_fit.png (chi from strength against s_e/s, the fit and Khalili & Khabbaz's 0.55),
capillary_sensitivity.png (when tables/capillary_sensitivity_curves.csv exists: the capillary
stress of each coupling choice against s, estimated without DEM, beside chi s of the DEM tests),
model_comparison.png (when tables/model_comparison.csv exists, study.compare_models: chi at
consolidation and from strength against S_r, and q_peak against s, for both water models).
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(v):
    try:
        x = float(v)
        return x if math.isfinite(x) else float("nan")
    except (TypeError, ValueError):
        return float("nan")


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)


def fig_swrc(d, out, summary):
    path = os.path.join(d, "swrc", "swrc.csv")
    if not os.path.exists(path):
        return
    r = rows(path)
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    last_dry = None
    for branch, style, label in (("drying", "-", "primary drainage"), ("wetting", "--", "main wetting")):
        pts = [(num(x["suction_Pa"]) / 1e3, num(x["degree_of_saturation"])) for x in r
               if x["branch"] == branch and num(x["suction_Pa"]) > 0]
        if branch == "wetting" and pts and last_dry:
            pts.insert(0, last_dry)  # wetting starts from the end of the drying branch
        if pts:
            ax.step([p[0] for p in pts], [p[1] for p in pts], style, where="post", label=label)
            if branch == "drying":
                last_dry = pts[-1]
    se = summary.get("air_entry_suction_Pa")
    if se:
        ax.axvline(se / 1e3, color="0.5", lw=0.8, ls=":")
        ax.text(se / 1e3, 0.05, " s_e = %.1f kPa" % (se / 1e3), color="0.3", fontsize=8)
    ax.set_xscale("log")
    ax.set_xlabel("suction s [kPa]")
    ax.set_ylabel("degree of saturation S_r [-]")
    ax.set_ylim(0, 1.05)
    ax.set_title("Soil-water retention curve (cf. paper Fig. 1)")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    save(fig, os.path.join(out, "fig1_swrc.png"))


def fig_curves(d, out):
    path = os.path.join(d, "tables", "fig2_fig3_triaxial_curves.csv")
    r = rows(path)
    by = {}
    for x in r:
        by.setdefault(num(x["suction_Pa"]), []).append(x)
    suctions = sorted(by)
    n = max(len(suctions), 1)
    cols = min(3, n)
    nrows = (n + cols - 1) // cols
    for name, col, label, scale in (
            ("fig2_deviator_stress.png", "deviator_stress_Pa", "deviator stress q [kPa]", 1e-3),
            ("fig3_volumetric_strain.png", "volumetric_strain", "volumetric strain ε_v [%]", 100.0)):
        fig, axes = plt.subplots(nrows, cols, figsize=(4.0 * cols, 3.0 * nrows), squeeze=False,
                                 sharex=True)
        for k, s in enumerate(suctions):
            ax = axes[k // cols][k % cols]
            pts = by[s]
            ax.plot([num(p["axial_strain"]) * 100 for p in pts], [num(p[col]) * scale for p in pts],
                    color="C%d" % (k % 10))
            ax.set_title("(%s) s = %g kPa" % (chr(ord("a") + k), s / 1e3), fontsize=10)
            ax.grid(alpha=0.3)
            if k % cols == 0:
                ax.set_ylabel(label)
            if col == "volumetric_strain":
                ax.axhline(0, color="0.6", lw=0.6)
        for k in range(len(suctions), nrows * cols):
            axes[k // cols][k % cols].axis("off")
        for ax in axes[-1]:
            ax.set_xlabel("axial strain ε_a [%]")
        fig.suptitle("Triaxial compression, σ3,net = 10 kPa (cf. paper Fig. %s; ε_v compression +)"
                     % ("2" if col == "deviator_stress_Pa" else "3"), fontsize=11)
        save(fig, os.path.join(out, name))


def fig_strength(d, out, summary):
    r = rows(os.path.join(d, "tables", "strength_suction.csv"))
    s = [num(x["suction_Pa"]) / 1e3 for x in r]
    fig, ax = plt.subplots(figsize=(8.5, 4.2))
    peak = [num(x["peak_deviator_stress_Pa"]) / 1e3 for x in r]
    noise = [2 * num(x.get("deviator_stress_noise_Pa")) / 1e3 for x in r]
    if any(math.isfinite(n) for n in noise):
        ax.errorbar(s, peak, yerr=[n if math.isfinite(n) else 0 for n in noise], fmt="o-",
                    capsize=3, label="peak (bars: ±2σ of q noise)")
    else:
        ax.plot(s, peak, "o-", label="peak")
    ax.plot(s, [num(x["critical_deviator_stress_Pa"]) / 1e3 for x in r], "s--", label="critical state")
    cap = [abs(num(x.get("consolidation_capillary_radial_stress_Pa"))) / 1e3 for x in r]
    if any(math.isfinite(c) and c > 0 for c in cap):
        ax.plot(s, cap, "d:", color="C4", label="|σ_cap,r| at consolidation (≈ χ s)")
    sb = [num(x.get("suction_times_mean_beta_Pa")) / 1e3 for x in r]
    if any(math.isfinite(c) and c > 0 for c in sb):
        ax.plot(s, sb, "v-.", color="C5", label="s·β̄ at consolidation (network)")
    smax = summary.get("suction_of_max_peak_strength_Pa")
    if smax is not None:
        ax.axvline(smax / 1e3, color="0.5", lw=0.8, ls=":")
    se = summary.get("air_entry_suction_Pa")
    if se:
        ax.axvline(se / 1e3, color="C2", lw=0.8, ls="-.", label="air entry s_e")
    ax.set_xlabel("suction s [kPa]")
    ax.set_ylabel("deviator stress q [kPa]")
    ax.set_title("Strength against suction (paper: largest near 40 kPa)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, framealpha=0.7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    save(fig, os.path.join(out, "strength_suction.png"))


def fig_chi_sr(d, out):
    r = [x for x in rows(os.path.join(d, "tables", "fig4_chi_saturation.csv")) if num(x["suction_Pa"]) > 0]
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    sr = [num(x["degree_of_saturation"]) for x in r]
    for col, mk, label in (("chi_consolidation", "o", "end of consolidation"), ("chi_peak", "^", "peak"),
                           ("chi_critical", "s", "critical state")):
        ax.plot(sr, [num(x[col]) for x in r], mk, label=label, mfc="none")
    ax.plot([0, 1], [0, 1], "k-", lw=0.8, label="χ = S_r")
    ax.set_xlim(0, 1.02)
    ax.set_ylim(bottom=0)
    ax.set_xlabel("degree of saturation S_r [-]")
    ax.set_ylabel("χ = (σ'_r − σ_net)/s [-]")
    ax.set_title("χ from contact stresses (cf. paper Fig. 4)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, os.path.join(out, "fig4_chi_saturation.png"))


def fig_chi_fit(d, out, summary):
    r = rows(os.path.join(d, "tables", "fig5_chi_fit.csv"))
    fit = summary.get("chi_fit", {})
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    used = [x for x in r if x["used_in_fit"] == "1"]
    other = [x for x in r if x["used_in_fit"] != "1"]
    ax.plot([num(x["air_entry_ratio"]) for x in used], [num(x["chi_strength"]) for x in used], "o",
            label="fitted (ascending part)")
    ax.plot([num(x["air_entry_ratio"]) for x in other], [num(x["chi_strength"]) for x in other], "o",
            mfc="none", color="0.5", label="other tests")
    xs = [0.05 + 0.95 * i / 100 for i in range(101)]
    if fit.get("ok"):
        om = fit["omega"]
        r2 = fit.get("r2")
        ax.plot(xs, [x ** om for x in xs], "-", color="C0",
                label="fit Ω = %.3f%s" % (om, "" if r2 is None else ", R² = %.3f" % r2))
    # Tests below the air entry (s_e/s > 1, where the law gives χ = 1) are shown too.
    ratios = [num(x["air_entry_ratio"]) for x in r]
    x_max = max([1.05] + [v + 0.05 for v in ratios if v == v and v < 1e3])
    ax.plot(xs + [x_max], [x ** 0.55 for x in xs] + [1.0], "--", color="C3",
            label="Khalili & Khabbaz Ω = 0.55 (χ = 1 for s ≤ s_e)")
    ax.set_xlim(0, x_max)
    ax.set_ylim(bottom=0)
    ax.set_xlabel("s_e / s [-]")
    ax.set_ylabel("χ from peak strength [-]")
    ax.set_title("χ = (s_e/s)^Ω (cf. paper Fig. 5)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="center right")  # clear of the points near χ = 0 and the law at 1
    save(fig, os.path.join(out, "fig5_chi_fit.png"))


def fig_sensitivity(d, out):
    path = os.path.join(d, "tables", "capillary_sensitivity_curves.csv")
    if not os.path.exists(path):
        return
    curves = {}
    for x in rows(path):
        curves.setdefault(x["variant"], []).append(x)
    fig, ax = plt.subplots(figsize=(7.5, 4.6))
    for k, (name, pts) in enumerate(curves.items()):
        style = dict(color="k", lw=2.2) if k == 0 else dict(color="C%d" % ((k - 1) % 10), lw=1.1)
        ax.plot([num(x["suction_Pa"]) / 1e3 for x in pts],
                [num(x["capillary_radial_stress_Pa"]) / 1e3 for x in pts], "-", label=name, **style)
    r = [x for x in rows(os.path.join(d, "tables", "fig4_chi_saturation.csv")) if num(x["suction_Pa"]) > 0]
    s = [num(x["suction_Pa"]) for x in r]
    ax.plot([v / 1e3 for v in s], [num(x["chi_strength"]) * v / 1e3 for x, v in zip(r, s)], "o",
            color="k", mfc="none", ms=7, label="DEM: χ s from peak strength")
    ax.plot([v / 1e3 for v in s], [num(x["chi_consolidation"]) * v / 1e3 for x, v in zip(r, s)], "s",
            color="0.4", ms=5, label="DEM: χ s at consolidation")
    ax.set_xlabel("suction s [kPa]")
    ax.set_ylabel("capillary stress σ_cap,r ≈ χ s [kPa]")
    ax.set_title("Capillary stress by model choice (estimate, no DEM)")
    ax.grid(alpha=0.3)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7, framealpha=0.7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    save(fig, os.path.join(out, "capillary_sensitivity.png"))


def fig_model_comparison(d, out):
    path = os.path.join(d, "tables", "model_comparison.csv")
    if not os.path.exists(path):
        return
    models = {}
    for x in rows(path):
        models.setdefault(x["water_model"], []).append(x)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.3))
    for k, (name, pts) in enumerate(models.items()):
        wet = [x for x in pts if num(x["suction_Pa"]) > 0]
        sr = [num(x["degree_of_saturation"]) for x in wet]
        a1.plot(sr, [num(x["chi_consolidation"]) for x in wet], "o", color="C%d" % k, mfc="none",
                label=name + ": consolidation")
        a1.plot(sr, [num(x["chi_strength"]) for x in wet], "^", color="C%d" % k,
                label=name + ": from peak strength")
        a2.plot([num(x["suction_Pa"]) / 1e3 for x in pts],
                [num(x["peak_deviator_stress_Pa"]) / 1e3 for x in pts], "o-", color="C%d" % k, label=name)
    a1.plot([0, 1], [0, 1], "k-", lw=0.8, label="χ = S_r")
    a1.set_xlim(0, 1.02)
    a1.set_xlabel("degree of saturation S_r [-]")
    a1.set_ylabel("χ [-]")
    a1.set_title("χ against S_r, both water models")
    a1.grid(alpha=0.3)
    a1.legend(fontsize=7)
    a2.set_xlabel("suction s [kPa]")
    a2.set_ylabel("q_peak [kPa]")
    a2.set_ylim(bottom=0)
    a2.set_title("Peak strength against suction")
    a2.grid(alpha=0.3)
    a2.legend(fontsize=8)
    save(fig, os.path.join(out, "model_comparison.png"))


def main():
    if len(sys.argv) != 2 or not os.path.isdir(sys.argv[1]):
        sys.exit(__doc__)
    d = sys.argv[1]
    out = os.path.join(d, "plots")
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(d, "summary.json")) as f:
        summary = json.load(f)
    fig_swrc(d, out, summary)
    fig_curves(d, out)
    fig_strength(d, out, summary)
    fig_chi_sr(d, out)
    fig_chi_fit(d, out, summary)
    fig_sensitivity(d, out)
    fig_model_comparison(d, out)


if __name__ == "__main__":
    main()
