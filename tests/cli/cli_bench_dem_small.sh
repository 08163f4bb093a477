#!/usr/bin/env bash
# `dempnm bench dem` on a tiny packing: one JSON line with the fields the issue asks for (and the
# phase split with --phases), the walls squeezed in, the same result on 1 and 2 threads; a bad
# --squeeze is refused; --specimen times a prepared specimen as it is (its particles and contacts;
# a box-mould one too, dry) and refuses what would change it; `bench cores` gives a positive round
# trip and refuses bad --cpus. Keeps the benchmarks from rotting; timings are not checked.
source "$(dirname "$0")/lib/common.bash" "$@"

cd "$WORK" || exit 1
write_tiny_packing tiny.csv

field() { # field NAME: the value of NAME in $OUT's last line
    /usr/bin/python3 -c 'import json,sys; print(json.loads(sys.argv[1].strip().splitlines()[-1])[sys.argv[2]])' "$OUT" "$1"
}

for t in 1 2; do
    run bench dem --packing tiny.csv --steps 40 --warmup 20 --squeeze 0.01 --threads $t --phases
    if [[ $RC -ne 0 ]]; then
        fail "bench dem --threads $t: exit $RC"$'\n'"$OUT"
        continue
    fi
    for f in particles steps threads contacts_per_particle seconds particle_steps_per_second \
        seconds_contacts seconds_integrate squeeze warmup_steps; do
        field "$f" >/dev/null 2>&1 || fail "bench dem --threads $t: no '$f' in: $OUT"
    done
    [[ $(field particles) == 36 ]] || fail "bench dem: particles $(field particles), expected 36"
    [[ $(field steps) == 40 ]] || fail "bench dem: steps $(field steps), expected 40"
    z[$t]=$(field contacts_per_particle)
done
[[ ${z[1]:-a} == "${z[2]:-b}" ]] || fail "bench dem: contacts per particle ${z[1]:-?} (1 thread) vs ${z[2]:-?} (2)"
/usr/bin/python3 -c "import sys; sys.exit(0 if float('${z[1]:-0}') > 0 else 1)" ||
    fail "bench dem: the squeezed tiny packing has no contacts"

expect_error "bench dem --squeeze 0.5" "--squeeze" -- bench dem --packing tiny.csv --squeeze 0.5

# --specimen: the prepared specimen's own particles, with its contacts.
printf '[compression]\ntarget_void_ratio = 0.0\n' >dense.toml
run prepare dense.toml --particles 100 --out spec --quiet --threads 1
[[ $RC -eq 0 ]] || fail "prepare: exit $RC"$'\n'"$OUT"
for t in 1 2; do
    run bench dem --specimen spec --steps 40 --warmup 20 --threads $t
    if [[ $RC -ne 0 ]]; then
        fail "bench dem --specimen --threads $t: exit $RC"$'\n'"$OUT"
        continue
    fi
    [[ $(field particles) == 100 ]] || fail "bench dem --specimen: particles $(field particles), expected 100"
    [[ $(field specimen) == spec ]] || fail "bench dem --specimen: specimen '$(field specimen)', expected 'spec'"
    s[$t]=$(field contacts_per_particle)
done
[[ ${s[1]:-a} == "${s[2]:-b}" ]] || fail "bench dem --specimen: contacts per particle ${s[1]:-?} (1 thread) vs ${s[2]:-?} (2)"
/usr/bin/python3 -c "import sys; sys.exit(0 if float('${s[1]:-0}') > 1 else 1)" ||
    fail "bench dem --specimen: the specimen at 80 kPa has ${s[1]:-?} contacts per particle, expected > 1"
expect_error "bench dem --specimen --set" "--set" "its own" -- bench dem --specimen spec --set contact.friction=0.3
expect_error "bench dem --specimen --squeeze" "--squeeze" -- bench dem --specimen spec --squeeze 0.01
expect_error "bench dem --specimen without a checkpoint" "specimen.checkpoint" -- bench dem --specimen .
# A box-mould specimen runs dry; its pore network would need the cylindrical mould.
run prepare dense.toml --particles 100 --set specimen.mould=box --set specimen.aspect_ratio=1 --out box --quiet --threads 1
[[ $RC -eq 0 ]] || fail "prepare (box): exit $RC"$'\n'"$OUT"
run bench dem --specimen box --steps 40 --warmup 20 --threads 1
[[ $RC -eq 0 && $(field particles) == 100 ]] || fail "bench dem --specimen (box mould): exit $RC"$'\n'"$OUT"
expect_error "bench dem --specimen (box) --beta network" "cylindrical mould" -- bench dem --specimen box --steps 40 --capillary 1e4 --beta network

# bench cores: the cache-line round trip between two CPUs (needs two).
if (($(nproc) >= 2)); then
    run bench cores --cpus 1,0 --round-trips 2000 --repeat 3
    [[ $RC -eq 0 ]] || fail "bench cores: exit $RC"$'\n'"$OUT"
    [[ $(field benchmark) == cores && $(field cpu_a) == 1 && $(field cpu_b) == 0 ]] ||
        fail "bench cores: wrong fields in: $OUT"
    /usr/bin/python3 -c "import sys; v = float(sys.argv[1]); sys.exit(0 if 0 < v < 1e7 else 1)" \
        "$(field round_trip_ns_median)" || fail "bench cores: round trip '$(field round_trip_ns_median)' ns"
fi
expect_error "bench cores --cpus 0,0" "--cpus" "twice" -- bench cores --cpus 0,0
expect_error "bench cores --cpus 0,99999" "--cpus" "online" -- bench cores --cpus 0,99999
expect_error "bench cores --cpus 0" "--cpus" "A,B" -- bench cores --cpus 0
expect_error "bench cores --cpus 0,1x" "--cpus" "A,B" -- bench cores --cpus 0,1x

finish
