#!/usr/bin/env bash
# `dempnm triaxial` end to end on a 300-sphere dense specimen sheared to 1 % at I = 1e-2: the
# contract's CSV header and summary fields, q rising from 0 to a peak, 1 and 2
# threads bit-identical, a killed run resumed from its checkpoint bit-identical; bad input (no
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
rows = list(csv.DictReader(open(f"{d}/triaxial.csv")))
q = [float(r["deviator_stress_Pa"]) for r in rows]
ev = [float(r["volumetric_strain"]) for r in rows]
assert q[0] < 0.3 * max(q), ("q does not rise", q[0], max(q))
# (no claim on dilation: at 1 % strain the quasi-static response of this specimen still contracts)
assert all(abs(e) < 0.02 for e in ev), ("volumetric strain beyond 2 % in 1 % of axial strain", ev)
PY
[[ -f t1/plots/q_axial_strain.png ]] || echo "note: no plot (matplotlib missing?)"

expect_ok "triaxial 2 threads" triaxial tx.toml --specimen spec --out t2 --threads 2 --quiet
cmp -s t1/triaxial.csv t2/triaxial.csv || fail "1 and 2 threads differ"

# Kill a run part way, then rerun the same command: it resumes from its checkpoint.
timeout -s KILL 6 "$DEMPNM" triaxial tx.toml --specimen spec --out t3 --threads 1 --quiet >/dev/null 2>&1
expect_ok "triaxial resumed" triaxial tx.toml --specimen spec --out t3 --threads 1 --quiet
cmp -s t1/triaxial.csv t3/triaxial.csv || fail "the resumed run differs from the uninterrupted one"

finish
