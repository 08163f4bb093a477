#!/usr/bin/env bash
# `dempnm wet` end to end on a 300-sphere dense specimen at s = 30 kPa: the stable summary names,
# χ from the contact stress equal to χ from the capillary stress, boundary = contact + capillary;
# `dempnm triaxial --suction` runs a short wetted shear with capillary stress in its CSV, boundary =
# contact + capillary stress at the end of consolidation and chi under the membrane two ways, and a
# wetted run killed after a shear checkpoint resumes bit-identical; bad input
# (a negative suction, a folder without a specimen checkpoint) is refused with a clear error and
# leaves no run folder.
source "$(dirname "$0")/lib/common.bash" "$@"
cd "$WORK" || exit 1

printf '[compression]\ntarget_void_ratio = 0.0\n' >dense.toml
run prepare dense.toml --particles 300 --out spec --quiet --threads 1
[[ $RC -eq 0 ]] || { fail "prepare: exit $RC"$'\n'"$OUT"; finish; }

expect_error "negative suction" "wetting.suction" -- wet --specimen spec --suction -5 --out bad1
[[ -e bad1 || -e bad1.partial ]] && fail "negative suction: a run folder was created"
mkdir -p empty
expect_error "no checkpoint" "specimen.checkpoint" -- wet --specimen empty --suction 1e4 --out bad2
[[ -e bad2 || -e bad2.partial ]] && fail "no checkpoint: a run folder was created"
expect_ok "wet --check" wet --specimen spec --suction 3e4 --check

expect_ok "wet 30 kPa" wet --specimen spec --suction 3e4 --out w30 --threads 1 --quiet
[[ -e w30.partial ]] && fail "w30.partial left behind"
/usr/bin/python3 - w30 <<'PY' || fail "wet summary checks"
import json, sys
j = json.load(open(sys.argv[1] + "/summary.json"))
for k in ["suction_Pa", "degree_of_saturation", "chi", "void_ratio", "unbalanced_force_ratio",
          "boundary_stress_Pa", "contact_stress_Pa", "capillary_stress_Pa"]:
    assert k in j, k
assert j["suction_Pa"] == 3e4
assert 0.0 < j["degree_of_saturation"] < 1.0, j["degree_of_saturation"]
assert abs(j["chi"] - j["chi_from_capillary_stress"]) < 0.01 * abs(j["chi"]), j
for a in range(3):
    b = j["boundary_stress_Pa"][a][a]
    s = j["contact_stress_Pa"][a][a] + j["capillary_stress_Pa"][a][a]
    assert abs(s - b) < 0.01 * abs(b), (a, b, s)
PY
for f in curves/wetting.csv wetted.checkpoint pores.vtu particles.pvd contacts.pvd; do
    [[ -s w30/$f ]] || fail "w30/$f missing"
done

cat >tx.toml <<'TOML'
[triaxial]
axial_strain_target = 0.005
inertial_number = 1e-2
critical_window = 0.002
output_strain_interval = 0.001
checkpoint_strain_interval = 0.003
consolidation_max_steps = 6000
unbalanced_force_ratio = 0.05
TOML
expect_ok "triaxial at 30 kPa" triaxial tx.toml --specimen spec --suction 3e4 --out t30 --threads 1 --quiet
/usr/bin/python3 - t30 <<'PY' || fail "wetted triaxial checks"
import csv, json, sys
j = json.load(open(sys.argv[1] + "/summary.json"))
assert j["suction_Pa"] == 3e4
c = j["consolidation"]
assert 0.0 < c["degree_of_saturation"] < 1.0 and c["chi"] is not None and c["chi"] > 0, c
rows = list(csv.DictReader(open(sys.argv[1] + "/triaxial.csv")))
assert rows and all(float(r["capillary_radial_stress_Pa"]) < 0 for r in rows), "capillary part"
# At the end of consolidation (the first row, in equilibrium to the case's unbalanced-force ratio
# 0.05): the boundary's stresses (platens; the membrane's, measured from its forces) equal the
# contact + capillary Love-Weber stresses, within 5 % of sigma_3.
r = rows[0]
for bnd, con, cap in [("axial_stress_Pa", "contact_axial_stress_Pa", "capillary_axial_stress_Pa"),
                      ("radial_stress_Pa", "contact_radial_stress_Pa", "capillary_radial_stress_Pa")]:
    b, s = float(r[bnd]), float(r[con]) + float(r[cap])
    assert abs(b - s) < 0.05 * 1e4, (bnd, b, "contact + capillary", s)
# chi under the membrane, two ways (model-brief 6): (sigma'_r - sigma_net,r) / s from the contact
# stress, and -sigma_cap,r / s from the capillary stress; they agree and lie in (0, 1).
suction = 3e4
chi_contact = c["chi"]
chi_cap = -c["capillary_radial_stress_Pa"] / suction
assert abs(chi_contact - (c["contact_radial_stress_Pa"] - c["radial_stress_Pa"]) / suction) < 1e-9, c
assert 0.0 < chi_cap < 1.0 and abs(chi_contact - chi_cap) < 0.05 * 1e4 / suction, (chi_contact, chi_cap)
assert j["lateral_boundary"] == "membrane" and j["escaped_particles"] == 0, j["lateral_boundary"]
PY

# A wetted test killed after a checkpoint along the shear resumes (at that checkpoint's step, with
# the network and the water state restored) bit-identical to the uninterrupted run.
sed -e 's/axial_strain_target = 0.005/axial_strain_target = 0.008/' \
    -e 's/checkpoint_strain_interval = 0.003/checkpoint_strain_interval = 0.002/' tx.toml >txr.toml
expect_ok "wetted triaxial, uninterrupted" triaxial txr.toml --specimen spec --suction 3e4 --out r1 --threads 1 --quiet
kill_after_shear_checkpoint r2 triaxial txr.toml --specimen spec --suction 3e4 --out r2 --threads 1 --quiet
if [[ -z $KILLED_AT ]]; then
    fail "wet kill/resume: $KILL_NOTE"
else
    expect_ok "wetted triaxial resumed" triaxial txr.toml --specimen spec --suction 3e4 --out r2 --threads 1 --quiet
    /usr/bin/python3 - r2 "$KILLED_AT" <<'PY' || fail "wet kill/resume: the resumed run's summary"
import json, sys
j = json.load(open(sys.argv[1] + "/summary.json"))
at = int(sys.argv[2])
assert j["resumed_from_step"] == at and at > j["shear_start_step"], (j["resumed_from_step"], at)
assert j["suction_Pa"] == 3e4
PY
    cmp -s r1/triaxial.csv r2/triaxial.csv || fail "the resumed wetted run differs from the uninterrupted one"
fi
# A consolidation that stops at its step cap says so (issue 16): equilibrium_reached = false.
sed -e 's/^consolidation_max_steps = .*/consolidation_max_steps = 200/' \
    -e 's/^axial_strain_target = .*/axial_strain_target = 0.003/' tx.toml >tx_cap.toml
expect_ok "triaxial at its consolidation cap" triaxial tx_cap.toml --specimen spec --suction 3e4 --out tcap --threads 1 --quiet
/usr/bin/python3 - tcap <<'PY' || fail "capped consolidation checks"
import json, sys
c = json.load(open(sys.argv[1] + "/summary.json"))["consolidation"]
assert c["equilibrium_reached"] is False, c
PY

# The pore-pressure model (issue 16): Terzaghi at saturation, s = 10 kPa below the air entry: on
# every axis the skeleton carries the net boundary stress plus s (chi = 1 within 2 %), the stress
# partition holds within 1 % and the summary names the model.
expect_error "unknown model" "coupling.model" -- wet --specimen spec --suction 1e4 --set coupling.model=other --out bad3
[[ -e bad3 || -e bad3.partial ]] && fail "unknown model: a run folder was created"
# The gap reach belongs to the interfacial-area force: set with pore_pressure it is refused.
expect_error "pore pressure with a gap" "coupling.gap_fraction" "pore_pressure" -- wet --specimen spec --suction 1e4 --set coupling.model=pore_pressure --set coupling.gap_fraction=0.1 --check
expect_ok "wet 10 kPa pore pressure" wet --specimen spec --suction 1e4 --set coupling.model=pore_pressure --out p10 --threads 1 --quiet
/usr/bin/python3 - p10 <<'PY' || fail "pore-pressure summary checks"
import json, sys
j = json.load(open(sys.argv[1] + "/summary.json"))
assert j["coupling"]["model"] == "pore_pressure", j["coupling"]
assert j["degree_of_saturation"] > 0.99, j["degree_of_saturation"]
assert all(abs(c - 1.0) < 0.02 for c in j["chi_axes"]), j["chi_axes"]
assert abs(j["chi"] - 1.0) < 0.02 and abs(j["chi_from_capillary_stress"] - 1.0) < 0.02, j
assert j["stress_partition_error"] < 0.01, j["stress_partition_error"]
assert j["capillary_pairs"] == 0, "no attraction at contacts in this model"
PY
# ... and in the triaxial's consolidation with the rigid mould.
sed -e 's/^\[triaxial\]/[triaxial]\nlateral_boundary = "cylinder"/' -e 's/^consolidation_max_steps = .*/consolidation_max_steps = 200000/' tx.toml >txp.toml
printf '[coupling]\nmodel = "pore_pressure"\n' >>txp.toml
expect_ok "triaxial pore pressure 10 kPa" triaxial txp.toml --specimen spec --suction 1e4 --out tp10 --threads 1 --quiet
/usr/bin/python3 - tp10 <<'PY' || fail "pore-pressure triaxial checks"
import json, sys
c = json.load(open(sys.argv[1] + "/summary.json"))["consolidation"]
assert c["equilibrium_reached"], c
assert abs(c["chi"] - 1.0) < 0.02, c
assert abs(c["capillary_radial_stress_Pa"] + 1e4) < 200, c
PY
finish
