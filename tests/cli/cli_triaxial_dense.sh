#!/usr/bin/env bash
# `dempnm triaxial` on a dense 500-sphere specimen with the membrane, to 3 % axial strain at
# I = 2.5e-3 and at half that rate: the consolidation comes to rest (membrane seated at the
# preparation stress, then unloaded to sigma_3 = 10 kPa) with the Love-Weber radial stress of the
# contacts + membrane within 3 % of sigma_3; the shear is quasi-static in the model brief's sense
# (section 4.4: halving the rate leaves the result unchanged): the mean q over 1-3 % differs by less
# than 15 % between the two rates (with the specimen's local damping 0.7 in the shear instead of
# triaxial.shear_local_damping = 0.05 it differs by 16-30 % per halving, measured on 2,000
# spheres: docs/architecture.md); the peak friction angle lies between the critical-state value of
# frictional spheres with mu = 0.5 and the dense limit (18-48 deg: Thornton 2000, Geotechnique
# 50(1); Huang et al. 2014, Granular Matter 16); no particle escapes. (Measured: 23.1 and 21.9 deg,
# q 11.3 and 10.3 kPa; this specimen, e = 0.64 under the membrane, does not dilate by 3 %.)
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
sed 's/inertial_number = 2.5e-3/inertial_number = 1.25e-3/' tx.toml >slow.toml
expect_ok "dense triaxial, half the rate" triaxial slow.toml --specimen spec --out slow --threads 1 --quiet
/usr/bin/python3 - t slow <<'PY' || fail "dense triaxial checks"
import csv, json, sys
d = sys.argv[1]
def mean_q(folder):
    q = [float(r["deviator_stress_Pa"]) for r in csv.DictReader(open(f"{folder}/triaxial.csv"))
         if 0.01 <= float(r["axial_strain"]) <= 0.0301]
    return sum(q) / len(q)
fast, slow = mean_q(d), mean_q(sys.argv[2])
assert abs(fast - slow) < 0.15 * slow, ("not quasi-static: q(I) vs q(I/2)", fast, slow)
j = json.load(open(f"{d}/summary.json"))
c = j["consolidation"]
assert c["membrane_seating_equilibrium_reached"], c
assert c["equilibrium_reached"], c
s3 = j["confining_stress_Pa"]
assert abs(c["contact_radial_stress_Pa"] / s3 - 1) < 0.03, ("LW radial", c["contact_radial_stress_Pa"])
assert abs(c["axial_stress_Pa"] / s3 - 1) < 0.02, ("platen stress", c["axial_stress_Pa"])
assert j["escaped_particles"] == 0, j["escaped_particles"]
assert j["membrane"]["open_edges"] == 0, j["membrane"]
assert j["shear_local_damping"] == 0.05, j["shear_local_damping"]
phi = j["peak"]["friction_angle_deg"]
assert 18.0 <= phi <= 48.0, ("phi'_peak", phi)
print(f"phi'_peak {phi:.1f} deg, q_peak {j['peak']['deviator_stress_Pa']:.0f} Pa at "
      f"{j['peak']['axial_strain']:.4f}, q over 1-3 % {fast:.0f} Pa (I/2: {slow:.0f} Pa), "
      f"max dilatancy {j['max_dilatancy']:.2f}, "
      f"LW radial {c['contact_radial_stress_Pa']:.0f} Pa, {j['steps']} steps")
PY
ls t/vtk/membrane_*.vtp >/dev/null 2>&1 || fail "no membrane .vtp snapshots"
finish
