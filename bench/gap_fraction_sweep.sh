#!/usr/bin/env bash
# chi at the end of the wet consolidation against coupling.gap_fraction (issue 16: "the paper's
# recipe, made honest"). PFC3D, where the paper ran, keeps contact objects for pairs that are
# close but not touching; a loop over "contacts" there reaches near pairs. Here the paper's force
# s pi r_min^2 beta acts on touching pairs only (g = 0) or also on pairs whose surface gap is below
# g r_min. One `dempnm wet` per (suction, g), then a table of S_r, chi and the capillary pairs per
# particle, with the pore_pressure model's chi beside it (a reference that obeys Terzaghi).
#
#   bench/gap_fraction_sweep.sh SPECIMEN_DIR [SUCTIONS] [GAPS]
#
#   SUCTIONS  space-separated suctions in Pa (default "10e3 40e3 100e3")
#   GAPS      space-separated gap fractions (default "0 0.05 0.1 0.2 0.3 0.5 1")
#
# Environment: DEMPNM (default build/release/apps/dempnm/dempnm), WORKDIR (default
# build/gap_fraction/<specimen name>), THREADS (per run, default 1), PYTHON (default
# /usr/bin/python3).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
if [[ $# -lt 1 || $# -gt 3 || "$1" == "-h" || "$1" == "--help" ]]; then
    sed -n '2,17p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
    exit 2
fi
spec="$(realpath "$1")"
suctions="${2:-10e3 40e3 100e3}"
gaps="${3:-0 0.05 0.1 0.2 0.3 0.5 1}"
[[ -f "$spec/specimen.checkpoint" ]] || { echo "gap_fraction_sweep: no specimen.checkpoint in '$spec'" >&2; exit 2; }
dempnm="${DEMPNM:-$root/build/release/apps/dempnm/dempnm}"
py="${PYTHON:-/usr/bin/python3}"
wd="${WORKDIR:-$root/build/gap_fraction/$(basename "$spec")}"
threads="${THREADS:-1}"
mkdir -p "$wd"
for s in $suctions; do
    for g in $gaps pp; do
        out="$wd/s${s}_g${g}"
        [[ -f "$out/summary.json" ]] && continue
        if [[ $g == pp ]]; then
            set_args=(--set coupling.model=pore_pressure)
        else
            set_args=(--set "coupling.gap_fraction=$g")
        fi
        "$dempnm" wet --specimen "$spec" --suction "$s" --out "$out" --threads "$threads" --quiet \
            "${set_args[@]}" >"$out.log" 2>&1 || { echo "gap_fraction_sweep: $out failed (see $out.log)" >&2; exit 1; }
    done
done
"$py" - "$wd" "$suctions" "$gaps" <<'PY'
import json, os, sys
wd, suctions, gaps = sys.argv[1], sys.argv[2].split(), sys.argv[3].split() + ["pp"]
head = ["s [kPa]", "S_r"] + [("g = " + g) if g != "pp" else "pore_pressure" for g in gaps]
print("chi at the end of the wet consolidation; * = unbalanced-force ratio above 5e-3")
print("| " + " | ".join(head) + " |")
print("|---" * len(head) + "|")
for s in suctions:
    cells, sr = [], None
    for g in gaps:
        j = json.load(open(os.path.join(wd, f"s{s}_g{g}", "summary.json")))
        sr = j["degree_of_saturation"] if sr is None else sr
        cells.append(f"{j['chi']:.3f}" + ("*" if j["unbalanced_force_ratio"] > 5e-3 else ""))
    print(f"| {float(s)/1e3:g} | {sr:.3f} | " + " | ".join(cells) + " |")
PY
