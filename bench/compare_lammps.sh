#!/usr/bin/env bash
# Side-by-side DEM step throughput: `dempnm bench dem` against LAMMPS (bench/lammps/in.dem_bench)
# on the same packing, 1 thread / 1 MPI rank and 2 threads / 2 MPI ranks.
#
#   bench/compare_lammps.sh PACKING.csv [STEPS] [REPEATS]
#
#   STEPS    timed steps per run (default 2000, as `dempnm bench dem`)
#   REPEATS  runs of each code at each thread count (default 5); the median is reported
#
# Environment (all optional):
#   DEMPNM    our executable         (default: build/release/apps/dempnm/dempnm)
#   LMP       LAMMPS executable      (default: lmp)
#   MPIRUN    MPI launcher           (default: mpirun)
#   MPIRUN_FLAGS  extra launcher flags (default: --bind-to none; root adds --allow-run-as-root)
#   THREADS   thread / rank counts   (default: "1 2")
#   KERNELS   our pair kernels to run side by side, e.g. "portable avx2 avx512" (default: "best",
#             the one dempnm picks for this CPU); each repeat runs every kernel, then LAMMPS
#   WORKDIR   where the data file, the logs and summary.json go
#             (default: build/compare_lammps/<packing name>)
#   PYTHON    python 3               (default: /usr/bin/python3)
#   SQUEEZE   0.005 (default): the walls of both codes moved in by that fraction of the
#             packing's bounding box, which holds a compressed packing at 5-6 contacts per
#             particle; 0: walls on the bounding box (the packing is released, ~2.5 contacts)
#   WARMUP    untimed steps before the timed ones (default 5000: the squeezed packing settles)
#   PIN       1 (default): the one-thread runs of a repeat pin both codes to the same CPU,
#             number (repeat mod CPUs), with taskset: on a shared virtual machine the cores can
#             differ in speed from minute to minute; 0: no pinning
#   LAMMPS_VISCOUS  0.25 (default): LAMMPS gets `fix viscous` with gamma = f x lightest
#             mass / dt (stable for f < 1), in place of the local damping it lacks; without it the
#             packing rings and does not keep the contacts ours keeps; 0: undamped (bench/README.md)
#
# Before each repeat at more than one thread, `dempnm bench cores` times the round trip of a cache
# line between CPUs 0 and 1: on a virtual machine the two-thread step follows it, so the table
# lists it per repeat beside the speeds (summary.json: core_round_trip_ns).
#
# Prints a table and one JSON line (also written to WORKDIR/summary.json). LAMMPS particle-steps
# per second = atoms x steps / the "Loop time" of the timed run; ours = its JSON
# particle_steps_per_second. Both leave WARMUP steps untimed.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"

if [[ $# -lt 1 || $# -gt 3 || "$1" == "-h" || "$1" == "--help" ]]; then
    sed -n '2,32p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
    [[ $# -ge 1 && ( "$1" == "-h" || "$1" == "--help" ) ]] && exit 0
    exit 2
fi
packing="$1"
steps="${2:-2000}"
repeats="${3:-5}"
[[ -f "$packing" ]] || { echo "compare_lammps: no packing file '$packing'" >&2; exit 2; }
[[ "$steps" =~ ^[1-9][0-9]*$ ]] || { echo "compare_lammps: STEPS must be a positive integer, got '$steps'" >&2; exit 2; }
[[ "$repeats" =~ ^[1-9][0-9]*$ ]] || { echo "compare_lammps: REPEATS must be a positive integer, got '$repeats'" >&2; exit 2; }

dempnm="${DEMPNM:-$root/build/release/apps/dempnm/dempnm}"
lmp="${LMP:-lmp}"
mpirun="${MPIRUN:-mpirun}"
py="${PYTHON:-/usr/bin/python3}"
threads_list="${THREADS:-1 2}"
kernels_list="${KERNELS:-best}"
viscous="${LAMMPS_VISCOUS:-0.25}"
mpiflags="${MPIRUN_FLAGS:---bind-to none}"
[[ "$(id -u)" == 0 ]] && mpiflags="--allow-run-as-root $mpiflags"
mpiflags="--oversubscribe $mpiflags"
input="$here/lammps/in.dem_bench"

[[ -x "$dempnm" ]] || { echo "compare_lammps: no dempnm executable at '$dempnm' (build it or set DEMPNM)" >&2; exit 2; }
command -v "$lmp" >/dev/null || { echo "compare_lammps: LAMMPS '$lmp' not found (set LMP)" >&2; exit 2; }
command -v "$mpirun" >/dev/null || { echo "compare_lammps: '$mpirun' not found (set MPIRUN)" >&2; exit 2; }

name="$(basename "$packing")"
name="${name%.*}"
wd="${WORKDIR:-$root/build/compare_lammps/$name}"
mkdir -p "$wd"
rm -f "$wd"/dempnm_t*.json "$wd"/lammps_t*.log "$wd"/cores_t*.json "$wd"/summary.json

echo "compare_lammps: converting $packing -> $wd/$name.data" >&2
"$py" "$here/lammps/csv_to_data.py" "$packing" "$wd/$name.data" > "$wd/packing.json"
read -r kn skin < <("$py" -c 'import json,sys; d=json.load(open(sys.argv[1])); print(repr(d["kn_mean"]), repr(d["skin"]))' "$wd/packing.json")

pin="${PIN:-1}"
squeeze="${SQUEEZE:-0.005}"
warmup="${WARMUP:-5000}"
ncpu="$(nproc)"
pin_for() { # threads rep -> taskset prefix (one thread only)
    if [[ "$pin" == 1 && "$1" == 1 ]] && command -v taskset >/dev/null; then
        echo "taskset -c $(( $2 % ncpu ))"
    fi
}
run_ours() { # threads rep kernel
    local kernel_flag=()
    [[ "$3" != best ]] && kernel_flag=(--kernel "$3")
    $(pin_for "$1" "$2") "$dempnm" bench dem --packing "$packing" --steps "$steps" --threads "$1" \
        --squeeze "$squeeze" --warmup "$warmup" "${kernel_flag[@]}" \
        > "$wd/dempnm_t$1_k$3_r$2.json"
}
run_lammps() { # threads rep dt
    OMP_NUM_THREADS=1 $(pin_for "$1" "$2") "$mpirun" $mpiflags -np "$1" "$lmp" -in "$input" -nocite -echo none \
        -var data "$wd/$name.data" -var kn "$kn" -var dt "$3" -var steps "$steps" \
        -var skin "$skin" -var viscous "$viscous" -var squeeze "$squeeze" -var warmup "$warmup" -log "$wd/lammps_t$1_r$2.log" -screen none
}

# Our timestep (automatic) is read from our first run and given to LAMMPS.
dt=""
for t in $threads_list; do
    for ((r = 1; r <= repeats; r++)); do
        # With several threads, first the round trip of a cache line between CPUs 0 and 1
        # (`dempnm bench cores`): on a virtual machine the two-thread step follows it.
        if ((t > 1)); then
            "$dempnm" bench cores > "$wd/cores_t${t}_r$r.json" 2>/dev/null || rm -f "$wd/cores_t${t}_r$r.json"
        fi
        # Alternate the two codes so that background load hits both alike.
        for k in $kernels_list; do
            echo "compare_lammps: threads $t, repeat $r/$repeats: dempnm (kernel $k)" >&2
            run_ours "$t" "$r" "$k"
            if [[ -z "$dt" ]]; then
                dt="$("$py" -c 'import json,sys; print(repr(json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])["timestep_s"]))' "$wd/dempnm_t${t}_k${k}_r$r.json")"
                echo "compare_lammps: timestep $dt s, Kn $kn N/m, skin $skin m" >&2
            fi
        done
        echo "compare_lammps: threads $t, repeat $r/$repeats: LAMMPS ($t MPI rank(s))" >&2
        run_lammps "$t" "$r" "$dt"
    done
done

"$py" - "$wd" "$packing" "$steps" "$repeats" "$dt" "$threads_list" "$viscous" "$squeeze" "$warmup" "$kernels_list" <<'EOF'
import json, re, statistics, sys
wd, packing, steps, repeats, dt, threads_list, viscous, squeeze, warmup, kernels_list = sys.argv[1:11]
steps, repeats, dt = int(steps), int(repeats), float(dt)
pk = json.load(open(f"{wd}/packing.json"))

def ours(t, r, k):
    with open(f"{wd}/dempnm_t{t}_k{k}_r{r}.json") as f:
        return json.loads(f.read().strip().splitlines()[-1])

loop_re = re.compile(r"Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms")
def lammps(t, r):
    path = f"{wd}/lammps_t{t}_r{r}.log"
    text = open(path).read()
    m = re.search(r"^DEMBENCH_TIMED_BEGIN$(.*?)^DEMBENCH_TIMED_END$", text, re.M | re.S)
    if not m:
        sys.exit(f"compare_lammps: {path}: no timed run (markers missing)")
    timed = m[1]
    m = loop_re.search(timed)
    if not m:
        sys.exit(f"compare_lammps: {path}: no 'Loop time' line in the timed run")
    secs, procs, nsteps, atoms = float(m[1]), int(m[2]), int(m[3]), int(m[4])
    if nsteps != steps:
        sys.exit(f"compare_lammps: {path}: timed run has {nsteps} steps, expected {steps}")
    builds = re.search(r"Neighbor list builds = (\d+)", timed)
    dangerous = re.search(r"Dangerous builds = (\d+)", timed)
    z = re.search(r"^DEMBENCH_CONTACTS_PER_PARTICLE ([-+.0-9eE]+)$", text, re.M)
    return {"procs": procs, "atoms": atoms, "seconds": secs, "psps": atoms * nsteps / secs,
            "rebuilds": int(builds[1]) if builds else None,
            "dangerous_builds": int(dangerous[1]) if dangerous else None,
            "contacts_per_particle": float(z[1]) if z else None}

def cores(t, r):
    try:
        with open(f"{wd}/cores_t{t}_r{r}.json") as f:
            return json.loads(f.read().strip().splitlines()[-1])["round_trip_ns_median"]
    except (OSError, ValueError, KeyError, IndexError):
        return None

rows = []
for t in threads_list.split():
  l = [lammps(t, r) for r in range(1, repeats + 1)]
  lm = statistics.median(x["psps"] for x in l)
  for k in kernels_list.split():
    o = [ours(t, r, k) for r in range(1, repeats + 1)]
    om = statistics.median(x["particle_steps_per_second"] for x in o)
    rows.append({
        "threads": int(t),
        "pair_kernel": o[-1].get("pair_kernel", k),
        "dempnm_psps_median": om,
        "lammps_psps_median": lm,
        "ratio_dempnm_over_lammps": om / lm,
        # the runs alternate (ours, LAMMPS, ours, ...): the median of the ratios of each pair
        "paired_ratio_median": statistics.median(
            a["particle_steps_per_second"] / b["psps"] for a, b in zip(o, l)),
        "dempnm_psps": [x["particle_steps_per_second"] for x in o],
        "lammps_psps": [x["psps"] for x in l],
        "dempnm_contacts_per_particle": o[-1]["contacts_per_particle"],
        "lammps_contacts_per_particle": l[-1]["contacts_per_particle"],
        "dempnm_rebuilds": o[-1].get("rebuilds"),
        "lammps_rebuilds": l[-1]["rebuilds"],
        "lammps_dangerous_builds": l[-1]["dangerous_builds"],
        # per repeat, measured just before it (threads > 1): the CPUs' cache-line round trip
        "core_round_trip_ns": [cores(t, r) for r in range(1, repeats + 1)] if int(t) > 1 else [],
    })

n = pk["particles"]
print(f"packing {packing}: {n} particles, squeeze {squeeze}, warm-up {warmup} steps, "
      f"Z0 = {pk['contacts_per_particle']:.2f}, "
      f"steps {steps}, repeats {repeats}, dt {dt:.4g} s, LAMMPS Kn {pk['kn_mean']:.4g} N/m "
      f"(our kn {pk['kn_min']:.4g}..{pk['kn_max']:.4g}), skin {pk['skin']:.4g} m")
hdr = f"{'threads':>7}  {'kernel':>8}  {'dempnm [p-steps/s]':>19}  {'LAMMPS [p-steps/s]':>19}  {'ours/LAMMPS':>11}  {'paired':>7}  {'Z ours/LAMMPS':>13}"
print(hdr)
print("-" * len(hdr))
for r in rows:
    z = f"{r['dempnm_contacts_per_particle']:.2f}/{r['lammps_contacts_per_particle']:.2f}" \
        if r["lammps_contacts_per_particle"] is not None else "-"
    print(f"{r['threads']:>7}  {r['pair_kernel']:>8}  {r['dempnm_psps_median']:>19.4g}  {r['lammps_psps_median']:>19.4g}  "
          f"{r['ratio_dempnm_over_lammps']:>11.3f}  {r['paired_ratio_median']:>7.3f}  {z:>13}")
multi = [r for r in rows if r["core_round_trip_ns"] and None not in r["core_round_trip_ns"]]
if multi:
    print("per repeat, threads > 1: the round trip of a cache line between CPUs 0 and 1 just before "
          "it (dempnm bench cores), and the speeds [M p-steps/s]")
    for r in multi:
        print(f"  {r['threads']} threads, {r['pair_kernel']:>8}: " + "  ".join(
            f"{ns:.0f} ns: {a / 1e6:.1f} vs {b / 1e6:.1f}"
            for ns, a, b in zip(r["core_round_trip_ns"], r["dempnm_psps"], r["lammps_psps"])))
if float(viscous) > 0:
    print(f"LAMMPS with fix viscous, gamma = {viscous} x lightest mass / dt (not like-for-like damping)")
for r in rows:
    zo, zl = r["dempnm_contacts_per_particle"], r["lammps_contacts_per_particle"]
    if zl is not None and zo > 0 and abs(zl - zo) > 0.25 * zo:
        print(f"WARNING: at {r['threads']} thread(s) the runs end with {zo:.2f} (ours) and {zl:.2f} "
              "(LAMMPS) contacts per particle: the codes did different amounts of contact work, "
              "so the ratio is not like-for-like (fewer STEPS, or LAMMPS_VISCOUS, see README.md)")
summary = {"benchmark": "dem_vs_lammps", "packing": packing, "particles": n, "steps": steps,
           "repeats": repeats, "timestep_s": dt, "lammps_kn": pk["kn_mean"], "skin": pk["skin"],
           "lammps_viscous": float(viscous), "squeeze": float(squeeze), "warmup": int(warmup),
           "results": rows}
line = json.dumps(summary)
open(f"{wd}/summary.json", "w").write(line + "\n")
print(line)
EOF
