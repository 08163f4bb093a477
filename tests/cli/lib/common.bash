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

# finish: the exit status of the script.
finish() {
    if [[ $FAILURES -ne 0 ]]; then
        echo "$0: $FAILURES check(s) failed" >&2
        exit 1
    fi
    echo "$0: all checks passed"
    exit 0
}
