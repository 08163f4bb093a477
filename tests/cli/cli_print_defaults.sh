#!/usr/bin/env bash
# `dempnm print-defaults COMMAND` prints "every parameter of a command with unit, allowed range and
# default, as a valid case file" (README): each one, fed back to its command as a case file, is
# accepted (`--check` validates without running), documents every key, and re-reads to the same
# values; an unknown command fails cleanly.
source "$(dirname "$0")/lib/common.bash" "$@"

cd "$WORK" || exit 1
write_tiny_packing tiny.csv

for cmd in prepare swrc run; do
    run print-defaults "$cmd"
    if [[ $RC -ne 0 ]]; then
        fail "print-defaults $cmd: exit status $RC:"$'\n'"$OUT"
        continue
    fi
    printf '%s\n' "$OUT" >"defaults_$cmd.toml"
    keys=$(grep -cE '^[a-z_]+ = ' "defaults_$cmd.toml")
    [[ $keys -ge 5 ]] || fail "print-defaults $cmd: only $keys keys"
    # Every key is preceded by its comment line (doc, unit, allowed range or choices).
    awk -v cmd="$cmd" '
        /^[a-z_]+ = / { if (prev !~ /^# .*\[.*\]/) { print "print-defaults " cmd ": key without its unit/range comment: " $0; bad = 1 } }
        { prev = $0 }
        END { exit bad }' "defaults_$cmd.toml" >&2 || fail "print-defaults $cmd: undocumented keys"
done

# Fed back as a case file, each is accepted by its command.
expect_ok "prepare accepts its defaults" prepare defaults_prepare.toml --check
expect_ok "run accepts its defaults" run defaults_run.toml --check
# swrc needs a packing (the default packing.file is empty): give it on the command line.
expect_ok "swrc accepts its defaults" swrc defaults_swrc.toml --packing tiny.csv --check
# The same files with command-line overrides.
expect_ok "prepare: defaults and --particles" prepare defaults_prepare.toml --particles 300 \
    --seed 9 --check
expect_ok "run: defaults and --particles" run defaults_run.toml --particles 300 --check

# Without an argument print-defaults prints the case file of `run`.
run print-defaults
[[ $RC -eq 0 && $OUT == "$(cat defaults_run.toml)" ]] ||
    fail "print-defaults without a command differs from 'print-defaults run'"
# The documented defaults: the paper's specimen for prepare, a 1,000-sphere demonstration at the
# paper-grade shear rate for run.
grep -qx 'particles = 20258' defaults_prepare.toml || fail "prepare: default particles is not 20258"
grep -qx 'particles = 1000' defaults_run.toml || fail "run: default particles is not 1000"
grep -qx 'target_void_ratio = 0.7' defaults_run.toml || fail "run: default e is not 0.70"
grep -qx 'inertial_number = 0.001' defaults_run.toml || fail "run: default I is not 1e-3"
grep -qx 'target_void_ratio = 0.66' defaults_prepare.toml || fail "prepare: default e is not 0.66"
grep -qx 'target_stress = 80000.0' defaults_prepare.toml || fail "prepare: default stress is not 80 kPa"

# Round trip: a swrc run from the defaults file resolves every parameter to the printed default
# (its run.toml is the resolved case) except the ones the command line set.
expect_ok "swrc from its defaults" swrc defaults_swrc.toml --packing tiny.csv --box "$TINY_BOX" \
    --vtk-steps 0 --quiet --out run_defaults
if [[ -f run_defaults/run.toml ]]; then
    strip() { grep -E '^[a-z_]+ = |^\[' "$1" | grep -vE '^(file|box|vtk_steps) = '; }
    diff <(strip defaults_swrc.toml) <(strip run_defaults/run.toml) >roundtrip.diff ||
        fail "swrc: the defaults did not re-read to the same values:"$'\n'"$(cat roundtrip.diff)"
else
    fail "swrc from its defaults: no run.toml"
fi

# An edited default that breaks a range is caught with the file and line.
sed 's/^friction = 0.5$/friction = -1.0/' defaults_prepare.toml >edited.toml
line=$(grep -n '^friction = -1.0$' edited.toml | head -1 | cut -d: -f1)
if [[ -n $line ]]; then
    expect_error "prepare: an edited default out of range" "edited.toml:$line" "friction" \
        -- prepare edited.toml --check
else
    fail "prepare defaults: no 'friction = 0.5' line to edit"
fi

# An unknown command fails cleanly, naming the known ones, and prints no case file.
run print-defaults no_such_command
if [[ $RC -eq 0 || $RC -ge 124 ]]; then
    fail "print-defaults no_such_command: exit status $RC, expected a clean error"
fi
for n in no_such_command run prepare swrc; do
    [[ $OUT == *"$n"* ]] || fail "print-defaults no_such_command: message lacks '$n':"$'\n'"$OUT"
done
[[ $OUT != *"particles ="* ]] || fail "print-defaults no_such_command printed a case file"

finish
