#!/usr/bin/env python3
"""A small study from Python: a 300-sphere specimen, its SWRC, one triaxial test at each of three
suctions (to 1 % axial strain), and the effective-stress parameter chi against the degree of
saturation S_r, plotted into OUT/chi_Sr.png. It takes a few minutes on two cores.

After the README's set-up (the module is built with the rest):

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/small_study.py [OUT]

OUT defaults to runs/py_small_study. Run it again on the same OUT to resume it (Ctrl-C stops it
cleanly): the finished stages and tests are kept.
"""
import sys

import matplotlib

matplotlib.use("Agg")  # a file, no display
import matplotlib.pyplot as plt  # noqa: E402

import dempnm  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else "runs/py_small_study"

# The study's defaults (dempnm.defaults("study")), made small: every key as in a case file.
case = {
    "specimen.particles": 300,
    "compression.target_void_ratio": 0.0,  # as dense as the mould allows at this size
    "compression.final_unbalanced_force_ratio": 1e-2,
    "study.suctions": [0.0, 20e3, 40e3],
    "study.jobs": 2,  # tests at a time, each on
    "study.threads_per_test": 1,  # one thread
    "study.plots": False,  # the figure below instead of the study's own
    "triaxial.axial_strain_target": 0.01,
    "triaxial.inertial_number": 1e-2,  # a fast shear: a demonstration, not a measurement
    "triaxial.critical_window": 0.004,
    "triaxial.output_strain_interval": 0.0005,
    "triaxial.consolidation_max_steps": 6000,
    "triaxial.unbalanced_force_ratio": 0.05,
}


def show(stage, fraction, figures, done):
    """The progress of each stage, one line a stage (its last report) on stdout."""
    end = "\n" if done else "\r"
    print(f"[{stage}] {100 * fraction:5.1f} %  {figures}"[:110].ljust(110), end=end, flush=True)


summary = dempnm.run("study", case=case, out=out, progress=show, quiet=True)
print(f"air-entry suction s_e = {summary['air_entry_suction_Pa'] / 1e3:.3g} kPa"
      if "air_entry_suction_Pa" in summary else "study done")

r = dempnm.load(out)
chi = r.tables["tables/fig4_chi_saturation"]  # one row per suction; chi is NaN at s = 0
fig, ax = plt.subplots(figsize=(5, 4))
ax.plot(chi["degree_of_saturation"], chi["chi_peak"], "o", mfc="none", ms=11, label="at the peak")
ax.plot(chi["degree_of_saturation"], chi["chi_critical"], "s", ms=5, label="end of the test")
ax.plot(chi["degree_of_saturation"], chi["chi_consolidation"], "^", label="after consolidation")
for s_r, c, s in zip(chi["degree_of_saturation"], chi["chi_consolidation"], chi["suction_Pa"]):
    if s > 0:
        ax.annotate(f"s = {s / 1e3:g} kPa", (s_r, c), textcoords="offset points", xytext=(-30, 8),
                    fontsize=8)
ax.plot([0, 1], [0, 1], "k:", lw=0.8, label=r"$\chi = S_r$ (Bishop)")
ax.set_xlabel(r"degree of saturation $S_r$")
ax.set_ylabel(r"$\chi$")
ax.set_xlim(0, 1.05)
ax.set_ylim(0, 1.05)
ax.set_title(f"{r.summaries['specimen']['particles']} spheres, to "
             f"{100 * case['triaxial.axial_strain_target']:g} % strain at I = "
             f"{case['triaxial.inertial_number']:g} (a demonstration)", fontsize=9)
ax.legend(fontsize=8, loc="upper left")
fig.tight_layout()
fig.savefig(f"{out}/chi_Sr.png", dpi=120)
print(f"{out}/chi_Sr.png; the tables: {', '.join(n for n in r.tables if n.startswith('tables/'))}")
