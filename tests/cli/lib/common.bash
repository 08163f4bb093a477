# Shared helpers of the CLI tests (tests/cli/*.sh; this folder is not globbed as a test).
# Each test script runs as `bash script.sh /path/to/dempnm`.

set -u

if [[ $# -lt 1 || ! -x "$1" ]]; then
    echo "usage: bash $0 /path/to/dempnm (got '${1:-}', not an executable)" >&2
    exit 2
fi
DEMPNM=$(realpath "$1")
WORK=$(mktemp -d "${TMPDIR:-/tmp}/dempnm_cli.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
FAILURES=0

fail() {
    echo "FAIL: $*" >&2
    FAILURES=$((FAILURES + 1))
}

# run CMD...: runs dempnm with a time limit; sets RC and OUT (stdout and stderr together).
run() {
    OUT=$(timeout 120 "$DEMPNM" "$@" 2>&1)
    RC=$?
}

# expect_error WHAT NEEDLE... -- ARGS...: dempnm ARGS must exit non-zero (not by a signal, not by
# the time limit) with every NEEDLE (a fixed string) in its output.
expect_error() {
    local what=$1
    shift
    local needles=()
    while [[ $# -gt 0 && $1 != "--" ]]; do
        needles+=("$1")
        shift
    done
    shift
    run "$@"
    if [[ $RC -eq 0 ]]; then
        fail "$what: exit status 0, expected an error (dempnm $*)"
        return
    fi
    if [[ $RC -ge 124 ]]; then
        fail "$what: exit status $RC (time limit or crash), expected a clean error (dempnm $*)"$'\n'"$OUT"
        return
    fi
    local n
    for n in "${needles[@]}"; do
        if [[ $OUT != *"$n"* ]]; then
            fail "$what: the message does not contain '$n' (dempnm $*):"$'\n'"$OUT"
        fi
    done
}

# expect_ok WHAT ARGS...: dempnm ARGS must exit 0.
expect_ok() {
    local what=$1
    shift
    run "$@"
    if [[ $RC -ne 0 ]]; then
        fail "$what: exit status $RC, expected 0 (dempnm $*):"$'\n'"$OUT"
    fi
}

# write_tiny_packing FILE: 36 spheres (radius 6 to 8 um) on a jittered 3 x 3 x 4 grid of 20 um
# spacing (centre jitter +-1 um: neighbours stay >= 18 um apart, more than two radii), inside the
# box 0,0,0,60e-6,60e-6,80e-6 (every sphere >= 1 um from the walls).
TINY_BOX=0,0,0,60e-6,60e-6,80e-6
write_tiny_packing() {
    awk 'BEGIN {
        srand(1)
        print "x,y,z,r"
        for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) for (k = 0; k < 4; k++)
            printf "%.9e,%.9e,%.9e,%.9e\n", (10 + 20 * i + 2 * (rand() - 0.5)) * 1e-6,
                (10 + 20 * j + 2 * (rand() - 0.5)) * 1e-6, (10 + 20 * k + 2 * (rand() - 0.5)) * 1e-6,
                (6 + 2 * rand()) * 1e-6
    }' >"$1"
}

# state_step FILE: the step a triaxial.state file belongs to (uint32 version, then int64 step,
# little-endian).
state_step() {
    /usr/bin/python3 -c 'import struct, sys; print(struct.unpack_from("<q", open(sys.argv[1], "rb").read(), 4)[0])' "$1"
}

# kill_after_shear_checkpoint DIR ARGS...: start dempnm ARGS in the background, wait until DIR holds
# a checkpoint written after the first one (the end of consolidation), i.e. one along the shear,
# then kill the run with SIGKILL. Sets KILLED_AT (the step of the checkpoint it left, "" if the run
# ended before a second checkpoint) and KILL_NOTE (why it failed, or "").
kill_after_shear_checkpoint() {
    local dir=$1
    shift
    "$DEMPNM" "$@" >/dev/null 2>&1 &
    local pid=$! first="" step="" waited=0
    KILLED_AT=""
    KILL_NOTE=""
    while kill -0 "$pid" 2>/dev/null && [[ $waited -lt 2400 ]]; do
        if [[ -s $dir/triaxial.state && -s $dir/triaxial.checkpoint ]]; then
            step=$(state_step "$dir/triaxial.state" 2>/dev/null || echo "")
            [[ -z $first ]] && first=$step
            if [[ -n $step && $step != "$first" ]]; then
                kill -KILL "$pid" 2>/dev/null
                wait "$pid" 2>/dev/null
                if [[ -e $dir/summary.json ]]; then
                    KILL_NOTE="the run finished before it was killed"
                else
                    KILLED_AT=$(state_step "$dir/triaxial.state")
                fi
                return
            fi
        fi
        sleep 0.05
        waited=$((waited + 1))
    done
    kill -KILL "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
    KILL_NOTE="no checkpoint along the shear appeared (first checkpoint step '${first}')"
}

# stop_with_sigterm LOG WHEN -- ARGS...: start dempnm ARGS in the background (output to LOG), send
# it SIGTERM once the shell command WHEN succeeds, and wait. Sets STOP_RC (its exit status).
stop_with_sigterm() {
    local log=$1 when=$2
    shift 3
    "$DEMPNM" "$@" >"$log" 2>&1 &
    local pid=$!
    while kill -0 "$pid" 2>/dev/null && ! eval "$when"; do sleep 0.02; done
    kill -TERM "$pid" 2>/dev/null
    wait "$pid"
    STOP_RC=$?
}

# finish: the exit status of the script.
finish() {
    if [[ $FAILURES -ne 0 ]]; then
        echo "$0: $FAILURES check(s) failed" >&2
        exit 1
    fi
    echo "$0: all checks passed"
    exit 0
}
