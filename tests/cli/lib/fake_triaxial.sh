#!/usr/bin/env bash
# A stand-in for `dempnm triaxial` in the study CLI test while (or where) the real command is not
# built: DEMPNM_STUDY_TRIAXIAL=this_script makes `dempnm study` spawn it with the same arguments.
# It writes the contract's files (triaxial.csv, summary.json) from a closed form: σ3 = 10 kPa,
# φ' = 30° (N_φ = 3), χ = (20 kPa/s)^0.55 above 20 kPa, the effective capillary stress χ·s·e^(−s/60 kPa)
# (strength largest near 40 kPa), χ from stresses = that factor too. Deterministic, instant.
set -eu
out="" suction="" specimen=""
while [[ $# -gt 0 ]]; do
    case $1 in
    --out) out=$2; shift 2 ;;
    --suction) suction=$2; shift 2 ;;
    --specimen) specimen=$2; shift 2 ;;
    --threads) shift 2 ;;
    *) shift ;;
    esac
done
[[ -n $out && -n $suction && -f $specimen/specimen.checkpoint ]] || { echo "fake_triaxial: bad args" >&2; exit 2; }
mkdir -p "$out"
awk -v s="$suction" -v out="$out" 'BEGIN {
    sig = 10e3; se = 20e3
    chi = (s > se) ? (se / s) ^ 0.55 : 1.0
    eff = (s > 0) ? chi * s * exp(-s / 60e3) : 0
    sr = (s > se) ? (se / s) ^ 1.5 : 1.0
    qp = 2 * (sig + eff); qc = 0.8 * qp
    csv = out "/triaxial.csv"
    print "step,axial_strain,volumetric_strain,void_ratio,deviator_stress_Pa,mean_stress_Pa,axial_stress_Pa,radial_stress_Pa,contact_axial_stress_Pa,contact_radial_stress_Pa,capillary_axial_stress_Pa,capillary_radial_stress_Pa,degree_of_saturation,coordination_number,mechanical_coordination_number,fabric_anisotropy,inertial_number" > csv
    for (i = 0; i <= 20; i++) {
        ea = i * 0.002
        q = (ea < 0.01) ? qp * ea / 0.01 : qp - (qp - qc) * (ea - 0.01) / 0.03
        ev = 0.5 * ea - 30 * ea * ea
        printf "%d,%.9g,%.9g,0.66,%.9g,0,0,0,0,0,0,0,%.9g,5,5,0,0.001\n", i * 100, ea, ev, q, sr >> csv
    }
    close(csv)
    js = out "/summary.json"
    printf "{\n  \"suction_Pa\": %.17g,\n  \"confining_stress_Pa\": 10000,\n", s > js
    printf "  \"peak\": {\"deviator_stress_Pa\": %.17g, \"axial_strain\": 0.01, \"friction_angle_deg\": 30, \"contact_radial_stress_Pa\": %.17g},\n", qp, sig + eff >> js
    printf "  \"critical\": {\"deviator_stress_Pa\": %.17g, \"friction_angle_deg\": 27, \"void_ratio\": 0.7, \"contact_radial_stress_Pa\": %.17g},\n", qc, sig + 0.8 * eff >> js
    printf "  \"consolidation\": {\"void_ratio\": 0.66, \"degree_of_saturation\": %s, \"contact_radial_stress_Pa\": %.17g, \"capillary_radial_stress_Pa\": %.17g, \"chi\": null},\n", (s > 0 ? sprintf("%.17g", sr) : "1"), sig + eff, -eff >> js
    printf "  \"max_dilatancy\": 0.5,\n  \"escaped_particles\": 0,\n  \"steps\": 2000,\n  \"wall_seconds\": 0.01,\n  \"threads\": 1\n}\n" >> js
}'
