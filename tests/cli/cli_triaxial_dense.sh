#!/usr/bin/env bash
# `dempnm triaxial` on a dense 500-sphere specimen with the membrane, sheared slowly enough to be
# quasi-static at this size (I = 2.5e-3) to 3 % axial strain: the consolidation comes to rest
# (membrane seated at the preparation stress, then unloaded to sigma_3 = 10 kPa) with the
# Love-Weber radial stress of the contacts + membrane within 3 % of sigma_3; in shear the specimen
# dilates and its peak friction angle lies in the range published for dense frictional spheres
# with mu = 0.5 (30-48 deg: Thornton 2000, Geotechnique 50(1); Huang et al. 2014, Granular Matter
# 16; see bench/triaxial_validation.py, which also checks the critical state on a 2,000-sphere test
# to 20 %, beyond what CI can afford); no particle escapes.
source "$(dirname "$0")/lib/common.bash" "$@"
cd "$WORK" || exit 1

printf '[compression]\ntarget_void_ratio = 0.0\n' >dense.toml
run prepare dense.toml --particles 500 --out spec --quiet --threads 1
[[ $RC -eq 0 ]] || { fail "prepare: exit $RC"$'\n'"$OUT"; finish; }

cat >tx.toml <<'TOML'
[triaxial]
axial_strain_target = 0.03
inertial_number = 2.5e-3
critical_window = 0.01
output_strain_interval = 0.001
checkpoint_strain_interval = 0.03
snapshot_strain_interval = 0.0
TOML
expect_ok "dense triaxial" triaxial tx.toml --specimen spec --out t --threads 1 --quiet
/usr/bin/python3 - t <<'PY' || fail "dense triaxial checks"
import csv, json, sys
d = sys.argv[1]
j = json.load(open(f"{d}/summary.json"))
c = j["consolidation"]
assert c["membrane_seating_equilibrium_reached"], c
assert c["equilibrium_reached"], c
s3 = j["confining_stress_Pa"]
assert abs(c["contact_radial_stress_Pa"] / s3 - 1) < 0.03, ("LW radial", c["contact_radial_stress_Pa"])
assert abs(c["axial_stress_Pa"] / s3 - 1) < 0.02, ("platen stress", c["axial_stress_Pa"])
assert j["escaped_particles"] == 0, j["escaped_particles"]
assert j["membrane"]["open_edges"] == 0, j["membrane"]
assert j["max_dilatancy"] > 0.0 and j["final_volumetric_strain"] < 0.0, "a dense specimen dilates"
phi = j["peak"]["friction_angle_deg"]
assert 30.0 <= phi <= 48.0, ("phi'_peak", phi)
print(f"phi'_peak {phi:.1f} deg, q_peak {j['peak']['deviator_stress_Pa']:.0f} Pa at "
      f"{j['peak']['axial_strain']:.4f}, max dilatancy {j['max_dilatancy']:.2f}, "
      f"LW radial {c['contact_radial_stress_Pa']:.0f} Pa, {j['steps']} steps")
PY
ls t/vtk/membrane_*.vtp >/dev/null 2>&1 || fail "no membrane .vtp snapshots"
finish
