#!/usr/bin/python3
"""Check a finished dry `dempnm triaxial` run against what is published for frictional spheres.

Usage: bench/triaxial_validation.py RUN_DIR [RUN_DIR ...]

For each run folder (summary.json, triaxial.csv), prints the figures of issue 10 (q_peak, phi'_peak,
phi'_cs, the dilation, steps, wall time) and checks:
  * no particle escaped the membrane;
  * the specimen dilates: max_dilatancy > 0 and the volumetric strain at the end is negative
    (expansion);
  * a peak then softening: q_peak stands above the critical-state mean by more than twice the q
    noise over the critical window. The noise is a robust scale (1.4826 x the median absolute
    residual about the trend): a membrane test shows single-row drops of q at slip events
    (2,000 spheres: to 5 kPa from about 18), which would otherwise set the noise; the standard
    deviation is printed beside it;
  * phi'_peak in [30, 48] deg and phi'_cs in [18, 30] deg: the ranges of DEM triaxial tests on
    dense polydisperse frictional spheres without rolling resistance, inter-particle friction 0.5
    (Thornton 2000, Geotechnique 50(1):43-53; Huang, Hanley, O'Sullivan & Kwok 2014, Granular
    Matter 16:141-151: the critical-state friction angle of spheres saturates near 23-25 deg for
    mu >= 0.5; peak angles of dense packings at low pressure reach the low 40s; the ranges are
    read from those papers' figures, with a margin for our grading and boundary).
Caution (15 Dec 2026): the runs that passed these checks sheared with local damping 0.7, which
adds a rate-dependent strength (q halved at I = 1e-3 with the default triaxial.shear_local_damping
= 0.05; docs/architecture.md). Published peak angles from codes with the same damping may carry
the same excess; a quasi-static 2,000-sphere test to 20 % has not been checked against them yet.
The critical-state figures are means over the run's critical window (triaxial.critical_window).
A dense specimen that still dilates at the end of the test is not at critical state: the script
says so, and then checks instead the critical-state angle that Rowe's stress-dilatancy relation
gives from the same window (Rowe 1962, triaxial compression: sigma_1/sigma_3 = K_cs (1 + d) with
d = -d eps_v / d eps_a, K_cs = (1 + sin phi'_cs) / (1 - sin phi'_cs)).

Run it on a 2,000-sphere specimen sheared to 20 % at the default I = 1e-3 (about 4.6 M steps,
35-80 min on one core):
    build/release/apps/dempnm/dempnm prepare --particles 2000 --out runs/p2k
    build/release/apps/dempnm/dempnm triaxial --specimen runs/p2k --out runs/t2k
    bench/triaxial_validation.py runs/t2k
Exit status 0 when every check passes, 1 otherwise. Standard library only.
"""
import csv
import json
import math
import os
import sys

PEAK_RANGE = (30.0, 48.0)
CRITICAL_RANGE = (18.0, 30.0)


def slope(xs, ys):
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    return (sxy / sxx if sxx > 0 else 0.0), mx, my


def check(run):
    for name in ("summary.json", "triaxial.csv"):
        if not os.path.isfile(os.path.join(run, name)):
            sys.exit(f"{run}: no {name} (expected a finished 'dempnm triaxial' run folder)")
    with open(os.path.join(run, "summary.json")) as f:
        s = json.load(f)
    with open(os.path.join(run, "triaxial.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    ea = [float(r["axial_strain"]) for r in rows]
    ev = [float(r["volumetric_strain"]) for r in rows]
    q = [float(r["deviator_stress_Pa"]) for r in rows]
    window = s["critical"]["window_axial_strain"]
    tail = [k for k in range(len(rows)) if ea[k] >= ea[-1] - window]
    b, mx, my = slope([ea[k] for k in tail], [q[k] for k in tail])
    res = [q[k] - my - b * (ea[k] - mx) for k in tail]
    std = math.sqrt(sum(r * r for r in res) / max(len(res) - 2, 1))
    absres = sorted(abs(r) for r in res)
    mid = len(absres) // 2
    mad = absres[mid] if len(absres) % 2 else 0.5 * (absres[mid - 1] + absres[mid])
    noise = 1.4826 * mad
    d_end, _, _ = slope([ea[k] for k in tail], [ev[k] for k in tail])
    sa = [float(r["axial_stress_Pa"]) for r in rows]
    sr = [float(r["radial_stress_Pa"]) for r in rows]
    ratio = sum(sa[k] / sr[k] for k in tail) / len(tail)
    k_cs = ratio / (1.0 - d_end)
    phi_rowe = math.degrees(math.asin((k_cs - 1.0) / (k_cs + 1.0)))
    peak, crit = s["peak"], s["critical"]
    print(f"{run}: {s['particles']} spheres, {s['lateral_boundary']}, sigma_3 = "
          f"{s['confining_stress_Pa'] / 1e3:g} kPa, I = {s['inertial_number']:.3g}, "
          f"strain {ea[-1] * 100:.1f} %")
    print(f"  q_peak = {peak['deviator_stress_Pa'] / 1e3:.1f} kPa at {peak['axial_strain'] * 100:.2f} %,"
          f" phi'_peak = {peak['friction_angle_deg']:.1f} deg")
    print(f"  critical (last {window * 100:g} %): q = {crit['deviator_stress_Pa'] / 1e3:.1f} kPa, "
          f"phi'_cs = {crit['friction_angle_deg']:.1f} deg, e_cs = {crit['void_ratio']:.3f}; "
          f"q noise {noise / 1e3:.1f} kPa (robust; standard deviation {std / 1e3:.1f} kPa)")
    print(f"  max dilatancy {s['max_dilatancy']:.3f}, dilatancy over the last window "
          f"{-d_end:.3f}, final eps_v {s['final_volumetric_strain'] * 100:.2f} %")
    print(f"  Rowe: sigma_1/sigma_3 = {ratio:.3f} over the window, K_cs = {k_cs:.3f}, "
          f"phi'_cs = {phi_rowe:.1f} deg")
    print(f"  {s['steps']} steps ({s['shear_steps']} in shear), {s['wall_seconds']:.0f} s wall, "
          f"{s['threads']} thread(s); escaped particles {s['escaped_particles']}")
    failures = []
    if s["escaped_particles"] != 0:
        failures.append("particles escaped")
    if not (s["max_dilatancy"] > 0 and s["final_volumetric_strain"] < 0):
        failures.append("not dilatant")
    if not peak["deviator_stress_Pa"] - crit["deviator_stress_Pa"] > 2 * noise:
        failures.append("no softening beyond the noise")
    if not PEAK_RANGE[0] <= peak["friction_angle_deg"] <= PEAK_RANGE[1]:
        failures.append(f"phi'_peak outside {PEAK_RANGE}")
    dilating = -d_end > 0.1
    phi_cs = phi_rowe if dilating else crit["friction_angle_deg"]
    if dilating:
        print(f"  note: still dilating at the end ({-d_end:.2f}): not at critical state yet; "
              f"phi'_cs checked from Rowe's relation")
    if not CRITICAL_RANGE[0] <= phi_cs <= CRITICAL_RANGE[1]:
        failures.append(f"phi'_cs {phi_cs:.1f} outside {CRITICAL_RANGE}")
    print("  " + ("PASS" if not failures else "FAIL: " + "; ".join(failures)))
    return not failures


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    ok = all([check(run) for run in sys.argv[1:]])
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
