#!/usr/bin/env bash
# The box triaxial test in dempnm and YADE on the same packing (issue 17 §1), at both damping
# values, to a given strain (default 20 %), then bench/yade/compare_box.py for each. The set-up is
# that of bench/README.md ("Triaxial box test against YADE"); this script runs it end to end.
#
#   bench/yade/box_comparison.sh [STRAIN] [PARTICLES] [ALPHAS]
#
#   STRAIN     axial strain target (default 0.2)
#   PARTICLES  spheres of the box specimen (default 500)
#   ALPHAS     shear local damping values (default "0.05 0.7"), run side by side
#
# Environment: DEMPNM (default build/release/apps/dempnm/dempnm), WORKDIR (default
# build/yade_box/<PARTICLES>_<STRAIN>), YADE (default yade), PYTHON (default /usr/bin/python3).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
if [[ $# -gt 3 || "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
    sed -n '2,13p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
    exit 2
fi
strain="${1:-0.2}"
n="${2:-500}"
alphas="${3:-0.05 0.7}"
dempnm="${DEMPNM:-$root/build/release/apps/dempnm/dempnm}"
yade="${YADE:-yade}"
py="${PYTHON:-/usr/bin/python3}"
wd="${WORKDIR:-$root/build/yade_box/${n}_${strain}}"
mkdir -p "$wd"
cd "$wd"
if [[ ! -f spec/specimen.checkpoint ]]; then
    printf '[specimen]\nmould = "box"\n[compression]\ntarget_void_ratio = 0.0\n' >box.toml
    "$dempnm" prepare box.toml --particles "$n" --out spec --threads 1 --quiet >prepare.log 2>&1
fi
every=$("$py" -c "print(min(0.002, $strain / 40))")
one() {
    local a="$1"
    cat >"d$a.toml" <<TOML
[triaxial]
lateral_boundary = "box"
damping_reference = "rest"
shear_local_damping = $a
axial_strain_target = $strain
inertial_number = 1e-3
critical_window = $("$py" -c "print(min(0.05, $strain / 4))")
output_strain_interval = $every
checkpoint_strain_interval = 0.02
snapshot_strain_interval = $("$py" -c "print(min(0.02, $strain / 4))")
TOML
    local t0=$SECONDS
    "$dempnm" triaxial "d$a.toml" --specimen spec --out "d$a" --threads 1 --quiet >"d$a.log" 2>&1
    echo "dempnm alpha=$a: $((SECONDS - t0)) s" >>times.txt
    local dt rate
    dt=$("$py" -c "import json; print(json.load(open('d$a/summary.json'))['timestep_s'])")
    rate=$("$py" -c "import json; print(json.load(open('d$a/summary.json'))['strain_rate_per_s'])")
    t0=$SECONDS
    "$yade" -n -x "$here/triaxial_box.py" spec/packing.csv "y$a.csv" "dt=$dt" "strain_rate=$rate" \
        "strain=$strain" "alpha=$a" "every=$every" fixed_bottom=1 >"y$a.log" 2>&1
    echo "yade alpha=$a: $((SECONDS - t0)) s" >>times.txt
    "$py" "$here/compare_box.py" "d$a" "y$a.csv" 0.01 >"compare$a.txt"
}
pids=()
for a in $alphas; do
    one "$a" &
    pids+=($!)
done
status=0
for p in "${pids[@]}"; do wait "$p" || status=1; done
for a in $alphas; do
    echo "== alpha = $a"
    tail -n 25 "compare$a.txt"
done
cat times.txt
exit $status
