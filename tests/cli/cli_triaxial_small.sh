#!/usr/bin/env bash
# `dempnm triaxial` end to end on a 300-sphere dense specimen sheared to 1 % at I = 1e-2: the
# contract's CSV header and summary fields, q rising from 0 to a peak, 1 and 2
# threads bit-identical, a run killed after a checkpoint along the shear resumes from it (it says
# so, at that checkpoint's step) bit-identical, and so does one stopped by SIGTERM (a clean stop
# that writes its checkpoint first); the membrane's measured lateral stress near σ3 and
# equal to the contacts' Love–Weber radial stress at the end of consolidation; the "paper" preset
# (α = 0.7 on the particle velocity) named in summary.json and refused with a conflicting key; the
# box test (lateral_boundary = "box", side walls at σ3); the pore-pressure model under the
# membrane at s = 10 kPa (net radial stress σ3, contacts σ3 + s); the dry consolidation shared by
# two tests through --shared-consolidation, each bit-identical to its own; bad
# input (no
# specimen checkpoint, sigma_3 <= 0, a strain target beyond the specimen) is refused with a clear
# error and no run folder.
source "$(dirname "$0")/lib/common.bash" "$@"
cd "$WORK" || exit 1

printf '[compression]\ntarget_void_ratio = 0.0\n' >dense.toml
run prepare dense.toml --particles 300 --out spec --quiet --threads 1
[[ $RC -eq 0 ]] || { fail "prepare: exit $RC"$'\n'"$OUT"; finish; }

cat >tx.toml <<'TOML'
[triaxial]
axial_strain_target = 0.01
inertial_number = 1e-2
critical_window = 0.004
output_strain_interval = 0.001
checkpoint_strain_interval = 0.003
consolidation_max_steps = 6000
unbalanced_force_ratio = 0.05
TOML

mkdir -p empty
expect_error "no specimen checkpoint" "specimen.checkpoint" -- triaxial tx.toml --specimen empty --out bad1
[[ -e bad1 ]] && fail "no specimen checkpoint: bad1 was created"
printf '[triaxial]\nconfining_stress = 0\n' >zero.toml
expect_error "sigma_3 = 0" "triaxial.confining_stress" -- triaxial zero.toml --specimen spec --out bad2
[[ -e bad2 ]] && fail "sigma_3 = 0: bad2 was created"
printf '[triaxial]\naxial_strain_target = 0.55\n' >far.toml
expect_error "strain target too large" "beyond what the specimen allows" -- triaxial far.toml --specimen spec --out bad3
[[ -e bad3 ]] && fail "strain target: bad3 was created"

expect_ok "triaxial 1 thread" triaxial tx.toml --specimen spec --out t1 --threads 1 --quiet
header=$(head -1 t1/triaxial.csv)
want="step,axial_strain,volumetric_strain,void_ratio,deviator_stress_Pa,mean_stress_Pa,axial_stress_Pa,radial_stress_Pa,contact_axial_stress_Pa,contact_radial_stress_Pa,capillary_axial_stress_Pa,capillary_radial_stress_Pa,degree_of_saturation,coordination_number,mechanical_coordination_number,fabric_anisotropy,inertial_number"
[[ $header == "$want"* ]] || fail "triaxial.csv header: $header"
/usr/bin/python3 - t1 <<'PY' || fail "triaxial summary/curve checks"
import csv, json, sys
d = sys.argv[1]
j = json.load(open(f"{d}/summary.json"))
for k in ["suction_Pa", "confining_stress_Pa", "max_dilatancy", "escaped_particles", "steps",
          "inertial_number", "strain_rate_per_s", "wall_seconds", "threads"]:
    assert k in j, k
for k in ["deviator_stress_Pa", "axial_strain", "friction_angle_deg", "contact_radial_stress_Pa"]:
    assert k in j["peak"], k
for k in ["deviator_stress_Pa", "friction_angle_deg", "void_ratio", "contact_radial_stress_Pa"]:
    assert k in j["critical"], k
for k in ["void_ratio", "degree_of_saturation", "contact_radial_stress_Pa", "chi"]:
    assert k in j["consolidation"], k
assert j["suction_Pa"] is None and j["escaped_particles"] == 0
assert j["particles_outside_at_end"] == 0, j["particles_outside_at_end"]
assert j["preset"] == "quasi-static" and j["damping_reference"] == "affine", j["preset"]
assert j["shear_local_damping"] == 0.05, j["shear_local_damping"]
rows = list(csv.DictReader(open(f"{d}/triaxial.csv")))
q = [float(r["deviator_stress_Pa"]) for r in rows]
ev = [float(r["volumetric_strain"]) for r in rows]
assert q[0] < 0.3 * max(q), ("q does not rise", q[0], max(q))
# (no claim on dilation: at 1 % strain the quasi-static response of this specimen still contracts)
assert all(abs(e) < 0.02 for e in ev), ("volumetric strain beyond 2 % in 1 % of axial strain", ev)
# The membrane's lateral stress is measured from its forces on the particles: near sigma_3 (the
# radius-offset correction is approximate on a specimen this thin), but not the set value itself.
sr = [float(r["radial_stress_Pa"]) for r in rows]
assert all(abs(x - 1e4) < 0.04e4 for x in sr), ("lateral stress far from sigma_3", sr)
assert any(x != 1e4 for x in sr), "the lateral stress is the set pressure, not a measure"
PY
[[ -f t1/plots/q_axial_strain.png ]] || echo "note: no plot (matplotlib missing?)"

expect_ok "triaxial 2 threads" triaxial tx.toml --specimen spec --out t2 --threads 2 --quiet
cmp -s t1/triaxial.csv t2/triaxial.csv || fail "1 and 2 threads differ"

# The paper's settings as a preset: printed by print-defaults, recorded in run.toml and the summary,
# refused beside a key it fixes set otherwise; alpha = 0.7 on the particle velocity adds a
# rate-dependent strength, so at this rate (I = 1e-2) its peak q lies above the quasi-static one.
run print-defaults triaxial
[[ $OUT == *'preset = "quasi-static"'* ]] || fail "print-defaults triaxial: no triaxial.preset"
printf '[triaxial]\npreset = "paper"\nshear_local_damping = 0.05\n' >clash.toml
expect_error "paper preset with another damping" 'triaxial.preset = "paper"' "triaxial.shear_local_damping" -- triaxial clash.toml --specimen spec --out bad4
[[ -e bad4 ]] && fail "paper preset clash: bad4 was created"
{ cat tx.toml; echo 'preset = "paper"'; } >paper.toml
expect_ok "triaxial paper preset" triaxial paper.toml --specimen spec --out tp --threads 1 --quiet
grep -q '^shear_local_damping = 0.7' tp/run.toml || fail "paper preset: run.toml does not record shear_local_damping = 0.7"
grep -q '^damping_reference = "rest"' tp/run.toml || fail "paper preset: run.toml does not record damping_reference = rest"
/usr/bin/python3 - t1 tp <<'PY' || fail "paper preset summary"
import json, sys
q = json.load(open(sys.argv[1] + "/summary.json"))
p = json.load(open(sys.argv[2] + "/summary.json"))
assert p["preset"] == "paper" and p["shear_local_damping"] == 0.7, (p["preset"], p["shear_local_damping"])
assert p["damping_reference"] == "rest" and p["lateral_boundary"] == "membrane"
assert isinstance(p["paper_preset"]["specimen_matches_paper"], bool), p["paper_preset"]
assert p["peak"]["deviator_stress_Pa"] > q["peak"]["deviator_stress_Pa"], (p["peak"], q["peak"])
PY
# A rerun of the recorded case is accepted (run.toml is a valid case with the preset's values).
expect_ok "paper preset: run.toml as a case" triaxial tp/run.toml --specimen spec --check

# The box test (issue 17's peer test with six rigid frictionless walls): a box specimen sheared
# with triaxial.lateral_boundary = "box"; the side walls hold sigma_3 (servo with the lateral rate
# as a feed-forward) within 10 % at every row; a box specimen with the membrane, a cylindrical one
# with "box", and "box" with --suction are refused.
printf '[specimen]\nmould = "box"\n[compression]\ntarget_void_ratio = 0.0\n' >box.toml
run prepare box.toml --particles 300 --out bspec --quiet --threads 1
[[ $RC -eq 0 ]] || fail "prepare box: exit $RC"$'\n'"$OUT"
{ cat tx.toml; echo 'lateral_boundary = "box"'; } >txb.toml
expect_error "box specimen, membrane" "a box specimen" 'lateral_boundary = "box"' -- triaxial tx.toml --specimen bspec --out bad5
expect_error "cylindrical specimen, box" "a cylindrical specimen" -- triaxial txb.toml --specimen spec --out bad6
expect_error "box with suction" "dry only" -- triaxial txb.toml --specimen bspec --suction 3e4 --out bad7
expect_ok "triaxial box" triaxial txb.toml --specimen bspec --out tb --threads 1 --quiet
/usr/bin/python3 - tb <<'PY' || fail "box triaxial checks"
import csv, json, sys
j = json.load(open(sys.argv[1] + "/summary.json"))
assert j["lateral_boundary"] == "box" and "membrane" not in j, j["lateral_boundary"]
rows = list(csv.DictReader(open(sys.argv[1] + "/triaxial.csv")))
sr = [float(r["radial_stress_Pa"]) for r in rows]
assert all(abs(x - 1e4) < 0.1e4 for x in sr), ("side walls off sigma_3", sr)
q = [float(r["deviator_stress_Pa"]) for r in rows]
assert q[0] < 0.3 * max(q), ("q does not rise", q)
PY

# The pore-pressure model under the membrane (docs/coupling.md, "Boundaries"): the run is no
# longer refused; at s = 10 kPa (below the air entry) the membrane passes the water's pull on to
# the skeleton and reports its net lateral stress, so along the whole test the radial stress is
# sigma_3 (not sigma_3 + s: the old fault) and the contacts carry sigma_3 + s (chi = 1; before,
# the summary's chi was -0.01). This specimen is not at rest (unbalanced-force ratio 0.1 at the
# 6,000-step cap, a row's partition off by up to ~25 % at I = 1e-2), so chi is checked within 0.1
# at consolidation and as the mean over the rows; the regression test checks 2 % at rest.
expect_ok "triaxial pore pressure, membrane" triaxial tx.toml --specimen spec --suction 1e4 --set coupling.model=pore_pressure --out tw --threads 1 --quiet
/usr/bin/python3 - tw <<'PY' || fail "pore pressure under the membrane"
import csv, json, sys
j = json.load(open(sys.argv[1] + "/summary.json"))
c, m = j["consolidation"], j["membrane"]
assert abs(c["radial_stress_Pa"] / 1e4 - 1) < 0.02, ("net radial stress", c["radial_stress_Pa"])
assert abs(c["chi"] - 1) < 0.1, ("chi at consolidation", c["chi"])
assert m["fluid_tension_Pa"] > 0.95e4, ("the membrane's pull", m["fluid_tension_Pa"])
rows = list(csv.DictReader(open(sys.argv[1] + "/triaxial.csv")))
chi = []
for r in rows:
    sr, cr = float(r["radial_stress_Pa"]), float(r["contact_radial_stress_Pa"])
    assert abs(sr - 1e4) < 0.04e4, ("net radial stress off sigma_3", r["axial_strain"], sr)
    chi.append((cr - sr) / 1e4)
assert abs(sum(chi) / len(chi) - 1) < 0.1, ("mean chi in the shear", chi)
PY
expect_ok "triaxial pore pressure, membrane, 2 threads" triaxial tx.toml --specimen spec --suction 1e4 --set coupling.model=pore_pressure --out tw2 --threads 2 --quiet
cmp -s tw/triaxial.csv tw2/triaxial.csv || fail "pore pressure under the membrane: 1 and 2 threads differ"

# The shared dry consolidation (a study's tests: SpecimenTestRun::shared_consolidation). The first
# test writes the membrane's seating and the unloading to sigma_3 to shared/; a test of the same
# specimen and case at a suction reads them; each ends bit-identical to the test that ran its own
# (t1, tw). A case with another sigma_3 is refused, naming the difference.
expect_ok "shared consolidation, written" triaxial tx.toml --specimen spec --out sd --threads 2 --quiet --shared-consolidation shared
[[ -s shared/dry_consolidation.checkpoint ]] || fail "shared consolidation: nothing written"
cmp -s t1/triaxial.csv sd/triaxial.csv || fail "shared consolidation: the test that wrote it differs from t1"
expect_ok "shared consolidation, read" triaxial tx.toml --specimen spec --suction 1e4 --set coupling.model=pore_pressure --out sw --threads 1 --shared-consolidation shared
[[ $OUT == *"unloading to sigma_3 read from"* ]] || fail "shared consolidation: the wet test did not say it read it"$'\n'"$OUT"
cmp -s tw/triaxial.csv sw/triaxial.csv || fail "shared consolidation: the test that read it differs from tw"
/usr/bin/python3 - sd sw tw <<'PY' || fail "shared consolidation: summaries"
import json, sys
d, w, t = (json.load(open(p + "/summary.json"))["consolidation"] for p in sys.argv[1:])
assert d["dry_part_from"] is None and t["dry_part_from"] is None, (d["dry_part_from"], t["dry_part_from"])
assert w["dry_part_from"].endswith("shared/dry_consolidation.checkpoint"), w["dry_part_from"]
assert w["dry_part_wall_seconds"] == d["dry_part_wall_seconds"] > 0, (w, d)
for k in ["steps", "membrane_seating_steps", "membrane_seating_void_ratio", "void_ratio", "chi"]:
    assert w[k] == t[k], (k, w[k], t[k])
PY
{ cat tx.toml; echo 'confining_stress = 12000.0'; } >tx12.toml
expect_error "shared consolidation of another case" "dry_consolidation.checkpoint" "triaxial.confining_stress = 12000.0" -- triaxial tx12.toml --specimen spec --out bad8 --shared-consolidation shared
[[ -e bad8 ]] && fail "shared consolidation of another case: bad8 was created"
expect_error "shared consolidation of another case, --check" "triaxial.confining_stress = 12000.0" -- triaxial tx12.toml --specimen spec --shared-consolidation shared --check

# Kill a run once it has written a checkpoint along the shear, then rerun the same command: it
# must say that it resumed, at that checkpoint's step, and end bit-identical to the uninterrupted
# run.
kill_after_shear_checkpoint t3 triaxial tx.toml --specimen spec --out t3 --threads 1 --quiet
if [[ -z $KILLED_AT ]]; then
    fail "kill/resume: $KILL_NOTE"
else
    [[ -s t3/triaxial.checkpoint ]] || fail "kill/resume: no checkpoint after the kill"
    expect_ok "triaxial resumed" triaxial tx.toml --specimen spec --out t3 --threads 1 --quiet
    /usr/bin/python3 - t1 t3 "$KILLED_AT" <<'PY' || fail "kill/resume: the resumed run's summary"
import json, sys
fresh = json.load(open(sys.argv[1] + "/summary.json"))
resumed = json.load(open(sys.argv[2] + "/summary.json"))
at = int(sys.argv[3])
assert fresh["resumed_from_step"] is None, fresh["resumed_from_step"]
assert resumed["resumed_from_step"] == at, (resumed["resumed_from_step"], at)
# a checkpoint along the shear, not the one written at the end of consolidation
assert at > resumed["shear_start_step"], (at, resumed["shear_start_step"])
PY
    cmp -s t1/triaxial.csv t3/triaxial.csv || fail "the resumed run differs from the uninterrupted one"
    # The snapshots before the checkpoint are kept (not overwritten from number 0), so the series
    # and the localisation analysis of its snapshots are the uninterrupted run's.
    for f in particles.pvd membrane.pvd localisation.csv vtk/particles_000000.vtu; do
        cmp -s "t1/$f" "t3/$f" || fail "kill/resume: $f differs from the uninterrupted run's"
    done
fi

# The localisation analysis (lab/localisation.hpp) ran at the end: one row per snapshot interval,
# the whole shear and the critical window, and the local strain series for ParaView.
/usr/bin/python3 - t1 <<'PY' || fail "localisation outputs"
import csv, json, os, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/localisation.csv")))
kinds = [r["kind"] for r in rows]
assert kinds[-2:] == ["whole", "critical"] and kinds.count("interval") >= 1, kinds
for r in rows:
    assert r["pattern"] in ("uniform", "bulging", "shear band"), r["pattern"]
    assert float(r["specimen_shear"]) > 0, r
j = json.load(open(d + "/localisation.json"))
assert j["critical"]["band"]["pattern"] == rows[-1]["pattern"]
assert os.path.exists(d + "/strain.pvd") and os.path.exists(d + "/plots/localisation.png")
PY
expect_ok "localisation rerun" localisation --run t1 --threads 1
[[ $OUT == *"critical"* ]] || fail "localisation: no table printed"$'\n'"$OUT"
mkdir -p empty_run
expect_error "localisation without snapshots" "particles.pvd" -- localisation --run empty_run

# SIGTERM (as a study stops its tests; SIGINT, Ctrl-C, the same, but a shell's background job
# ignores it) along the shear is a clean stop: a checkpoint at that step, exit 143 and a message
# that says how to resume; the same command then resumes from it to the uninterrupted result.
"$DEMPNM" triaxial tx.toml --specimen spec --out t4 --threads 1 --quiet >t4.log 2>&1 &
pid=$!
while kill -0 "$pid" 2>/dev/null && [[ ! -s t4/triaxial.state ]]; do sleep 0.02; done
kill -TERM "$pid" 2>/dev/null
wait "$pid"
rc=$?
if [[ $rc -eq 0 ]]; then
    echo "note: the run ended before the SIGTERM reached it"
else
    [[ $rc -eq 143 ]] || fail "SIGTERM: exit $rc, expected 143"$'\n'"$(cat t4.log)"
    grep -q "stopped: triaxial, shear .*checkpoint written.*rerun the same command to resume" t4.log ||
        fail "SIGTERM: no clean-stop message"$'\n'"$(cat t4.log)"
    [[ ! -e t4/summary.json ]] || fail "SIGTERM: a summary.json was written"
    at=$(state_step t4/triaxial.state)
    expect_ok "triaxial resumed after SIGTERM" triaxial tx.toml --specimen spec --out t4 --threads 1 --quiet
    grep -q "\"resumed_from_step\": $at," t4/summary.json || fail "SIGTERM: not resumed from step $at"
    cmp -s t1/triaxial.csv t4/triaxial.csv || fail "SIGTERM: the resumed run differs from the uninterrupted one"
    cmp -s t1/particles.pvd t4/particles.pvd || fail "SIGTERM: the resumed snapshot series differs"
fi

finish
