#!/usr/bin/env bash
# `dempnm swrc` end to end on a tiny packing (36 spheres) in a given box: the run folder holds
# swrc.csv (documented header, a physically valid drainage curve), summary.json, run.toml and no
# half-written '*.tmp.*' file; the curve is bit-identical on 1 and 2 threads; with --imbibition the
# wetting branch follows the drying one.
source "$(dirname "$0")/lib/common.bash" "$@"

cd "$WORK" || exit 1
write_tiny_packing tiny.csv

# check_run DIR: the files of a finished swrc run.
check_run() {
    local dir=$1
    for f in swrc.csv summary.json run.toml; do
        [[ -s $dir/$f ]] || fail "$dir: $f missing or empty"
    done
    local left
    left=$(find "$dir" -name '*.tmp.*')
    [[ -z $left ]] || fail "$dir: leftover temporary files:"$'\n'"$left"
    local header
    header=$(head -1 "$dir/swrc.csv")
    [[ $header == suction_Pa,degree_of_saturation,branch* ]] ||
        fail "$dir/swrc.csv: header is '$header', expected it to start with 'suction_Pa,degree_of_saturation,branch'"
}

expect_ok "swrc on the tiny packing" swrc --packing tiny.csv --box "$TINY_BOX" --threads 1 \
    --out run1
check_run run1
# The drying curve: starts saturated at zero suction; suction >= 0 non-decreasing (events whose
# suctions differ by rounding only print alike), S_r in [0, 1] non-increasing along the drying
# branch, and air has entered by the end (S_r < 1).
awk -F, 'NR == 1 { next }
    {
        s = $1 + 0; sr = $2 + 0; n++
        if ($3 != "drying") { print "row " NR ": branch " $3 ", expected drying only"; bad = 1 }
        if (s < 0 || sr < 0 || sr > 1) { print "row " NR ": suction " s ", S_r " sr " out of range"; bad = 1 }
        if (n == 1 && (s != 0 || sr != 1)) { print "first row: suction " s ", S_r " sr ", expected 0, 1"; bad = 1 }
        if (n > 1 && (s < s_prev || sr > sr_prev)) { print "row " NR ": not a drying step"; bad = 1 }
        s_prev = s; sr_prev = sr
    }
    END {
        if (n < 3) { print n " rows, expected a curve"; bad = 1 }
        if (sr_prev >= 1) { print "air never entered: last S_r " sr_prev; bad = 1 }
        exit bad
    }' run1/swrc.csv >&2 || fail "run1/swrc.csv is not a valid drainage curve"

if command -v python3 >/dev/null; then
    # summary.json is valid JSON, and its packing porosity is 1 - (sphere volume)/(box volume).
    python3 - run1/summary.json tiny.csv <<'PY' || fail "run1/summary.json: see above"
import csv, json, math, sys
s = json.load(open(sys.argv[1]))
spheres = [float(r["r"]) for r in csv.DictReader(open(sys.argv[2]))]
solid = sum(4.0 / 3.0 * math.pi * r**3 for r in spheres)
n = 1.0 - solid / (60e-6 * 60e-6 * 80e-6)
got = s["porosity"]["packing"]
assert s["counts"]["spheres"] == len(spheres), s["counts"]
assert abs(got - n) < 1e-9, f"packing porosity {got}, expected {n}"
PY
fi

# Bit-identical results whatever the thread count (README).
expect_ok "swrc on 2 threads" swrc --packing tiny.csv --box "$TINY_BOX" --threads 2 --out run2
check_run run2
cmp -s run1/swrc.csv run2/swrc.csv || fail "swrc.csv differs between 1 and 2 threads"

# Drying then wetting: a wetting branch that goes back down in suction with S_r non-decreasing.
expect_ok "swrc with imbibition" swrc --packing tiny.csv --box "$TINY_BOX" --imbibition \
    --vtk-steps 0 --quiet --out run_imb
check_run run_imb
awk -F, 'NR == 1 { next }
    $3 == "drying" { if (wet) { print "row " NR ": drying after wetting"; bad = 1 } next }
    $3 == "wetting" {
        s = $1 + 0; sr = $2 + 0
        if (wet && (s > s_prev || sr < sr_prev)) { print "row " NR ": not a wetting step"; bad = 1 }
        wet++; s_prev = s; sr_prev = sr; next
    }
    { print "row " NR ": unknown branch " $3; bad = 1 }
    END { if (!wet) { print "no wetting branch"; bad = 1 } exit bad }' run_imb/swrc.csv >&2 ||
    fail "run_imb/swrc.csv: the wetting branch is not valid"

finish
