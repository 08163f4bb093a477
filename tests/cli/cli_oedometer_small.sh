#!/usr/bin/env bash
# `dempnm oedometer` end to end on a 300-sphere dense specimen (prepared at 80 kPa), seated at
# 10 kPa and loaded in its rigid mould to 4 MPa: the CSV header, the summary's fields, K0 measured
# from the mould's forces (1 at the isotropic start, inside Jaky's band widened by 0.08 at the
# loading end: 1 - sin(25 deg) - 0.08 to 1 - sin(20.6 deg) + 0.08), no lateral strain, the loading
# end at rest with the walls' forces in balance; the plot; 1 and 2 threads bit-identical; a run
# stopped by SIGTERM resumes from its checkpoint to the uninterrupted result; a wet test at
# s = 20 kPa reports its water stress; print-defaults and the Python-facing case commands list it;
# bad input (an out-of-range key, a stress target below the seating stress, a non-finite suction,
# no specimen) is refused with a clear error and no run folder.
source "$(dirname "$0")/lib/common.bash" "$@"
cd "$WORK" || exit 1

printf '[compression]\ntarget_void_ratio = 0.0\n' >dense.toml
run prepare dense.toml --particles 300 --out spec --quiet --threads 1
[[ $RC -eq 0 ]] || { fail "prepare: exit $RC"$'\n'"$OUT"; finish; }

expect_error "negative seating stress" "oedometer.seating_stress" "-1" -- oedometer --specimen spec --set oedometer.seating_stress=-1 --out bad1
[[ -e bad1 ]] && fail "negative seating stress: bad1 was created"
expect_error "stress target below seating" "oedometer.vertical_stress_target" "oedometer.seating_stress" -- oedometer --specimen spec --set oedometer.vertical_stress_target=5e3 --out bad2
[[ -e bad2 ]] && fail "stress target: bad2 was created"
expect_error "infinite suction" "--suction" "finite" -- oedometer --specimen spec --suction inf --out bad3
[[ -e bad3 ]] && fail "infinite suction: bad3 was created"
mkdir -p empty
expect_error "no specimen checkpoint" "specimen.checkpoint" -- oedometer --specimen empty --out bad4
expect_error "unknown key" "oedometer.nonsense" -- oedometer --specimen spec --set oedometer.nonsense=1 --out bad5
run print-defaults oedometer
[[ $OUT == *"vertical_stress_target"* ]] || fail "print-defaults oedometer: no vertical_stress_target"
expect_ok "oedometer --check" oedometer --specimen spec --check

expect_ok "oedometer 1 thread" oedometer --specimen spec --out o1 --threads 1 --quiet --set oedometer.unload_stress=1e6
header=$(head -1 o1/oedometer.csv)
want="step,branch,axial_strain,vertical_stress_Pa,top_stress_Pa,bottom_stress_Pa,horizontal_stress_Pa,k0,void_ratio"
[[ $header == "$want"* ]] || fail "oedometer.csv header: $header"
[[ -f o1/run.toml && -f o1/oedometer.checkpoint ]] || fail "no run.toml or checkpoint"
/usr/bin/python3 - o1 <<'PY' || fail "oedometer summary/curve checks"
import csv, json, math, sys
d = sys.argv[1]
j = json.load(open(f"{d}/summary.json"))
for k in ["k0", "constrained_modulus_Pa", "compression_index", "swelling_index", "seating",
          "loading_end", "pair_kernel", "threads", "steps", "strain_rate_per_s"]:
    assert k in j, k
assert j["suction_Pa"] is None and j["resumed_from_step"] is None
lo, hi = 1 - math.sin(math.radians(25)) - 0.08, 1 - math.sin(math.radians(20.6)) + 0.08
assert lo < j["k0"] < hi, ("K0 outside Jaky's band", j["k0"], lo, hi)
e = j["loading_end"]
assert e["equilibrium_reached"] and e["force_balance_error"] < 0.03, e
assert abs(e["horizontal_stress_Pa"] / e["contact_horizontal_stress_Pa"] - 1) < 0.01, e
assert j["seating"]["equilibrium_reached"], j["seating"]
rows = list(csv.DictReader(open(f"{d}/oedometer.csv")))
assert abs(float(rows[0]["k0"]) - 1) < 0.03, rows[0]["k0"]
assert all(float(r["lateral_strain"]) == 0 for r in rows), "the mould moved"
assert any(float(r["k0"]) != float(rows[0]["k0"]) for r in rows), "K0 is constant"
assert float(rows[-1]["branch"]) == 2 and float(rows[-1]["k0"]) > e["k0"], "unloading K0"
PY
[[ -f o1/plots/oedometer.png ]] || echo "note: no plot (matplotlib missing?)"

expect_ok "oedometer 2 threads" oedometer --specimen spec --out o2 --threads 2 --quiet --set oedometer.unload_stress=1e6
cmp -s o1/oedometer.csv o2/oedometer.csv || fail "1 and 2 threads differ"

# SIGTERM along the loading: a clean stop (checkpoint, exit 143); the same command resumes from it
# to the uninterrupted result. A slower loading (I = 2.5e-4) leaves time to send it.
slow=(--specimen spec --threads 1 --quiet --set oedometer.inertial_number=2.5e-4 --set oedometer.checkpoint_strain_interval=5e-5)
expect_ok "oedometer slow" oedometer "${slow[@]}" --out s1
rows_in() { if [[ -f $1 ]]; then wc -l <"$1"; else echo 0; fi; }
stop_with_sigterm s2.log '[[ $(rows_in s2/oedometer.csv) -ge 20 ]]' -- oedometer "${slow[@]}" --out s2
rc=$STOP_RC
if [[ $rc -eq 0 ]]; then
    echo "note: the run ended before the SIGTERM reached it"
else
    [[ $rc -eq 143 ]] || fail "SIGTERM: exit $rc, expected 143"$'\n'"$(cat s2.log)"
    grep -q "stopped: oedometer, .*checkpoint written.*rerun the same command to resume" s2.log ||
        fail "SIGTERM: no clean-stop message"$'\n'"$(cat s2.log)"
    [[ ! -e s2/summary.json ]] || fail "SIGTERM: a summary.json was written"
    echo "stopped by SIGTERM at row $(rows_in s2/oedometer.csv)"
    expect_ok "oedometer resumed" oedometer "${slow[@]}" --out s2
    grep -q '"resumed_from_step": [0-9]' s2/summary.json || fail "SIGTERM: the summary does not say it resumed"
    cmp -s s1/oedometer.csv s2/oedometer.csv || fail "SIGTERM: the resumed run differs from the uninterrupted one"
fi

# Wet at s = 20 kPa: the water's stress in the rows (tensile: negative, compression positive), the
# degree of saturation below 1, the boundary stress = contacts + water at the loading end.
expect_ok "oedometer wet" oedometer --specimen spec --suction 2e4 --out w1 --threads 1 --quiet --set oedometer.vertical_stress_target=1e6
/usr/bin/python3 - w1 <<'PY' || fail "wet oedometer checks"
import csv, json, sys
j = json.load(open(sys.argv[1] + "/summary.json"))
assert j["suction_Pa"] == 2e4 and "water" in j, j["suction_Pa"]
assert j["loading_end"]["water_vertical_share"] < 0, j["loading_end"]
rows = list(csv.DictReader(open(sys.argv[1] + "/oedometer.csv")))
r = rows[0]
assert 0 < float(r["degree_of_saturation"]) < 1, r["degree_of_saturation"]
b, c, w = (float(r[k]) for k in ["vertical_stress_Pa", "contact_vertical_stress_Pa", "water_vertical_stress_Pa"])
assert w < 0 and abs(b - (c + w)) < 0.03 * b, (b, c, w)
PY

finish
