#!/usr/bin/env bash
# Bad packing CSV files given to `dempnm swrc --packing`: a non-zero exit, a message naming the file
# and the line (file:line) and what was wrong, and no run folder left behind.
source "$(dirname "$0")/lib/common.bash" "$@"

cd "$WORK" || exit 1
write_tiny_packing tiny.csv
good_line=$(sed -n 2p tiny.csv)

# bad_packing NAME LINE NEEDLE CONTENT: write CONTENT to NAME.csv; swrc must fail naming NAME.csv:LINE.
bad_packing() {
    local name=$1 line=$2 needle=$3 content=$4
    printf '%s' "$content" >"$name.csv"
    expect_error "packing $name" "$name.csv:$line:" "$needle" \
        -- swrc --packing "$name.csv" --box "$TINY_BOX" --out "run_$name"
    [[ -e run_$name ]] && fail "packing $name: the failed run left its run folder"
}

bad_packing wrong_header 1 "x,y,z,r" "x,y,z,radius_m
$good_line
"
bad_packing header_order 1 "x,y,z,r" "y,x,z,r
$good_line
"
bad_packing blank_then_bad_header 3 "x,y,z,r" "

a,b,c
"
bad_packing malformed_line 4 "expected a number" "x,y,z,r
$good_line
$good_line
1e-5,2e-5,oops,7e-6
$good_line
"
bad_packing missing_column 3 "expected 4" "x,y,z,r
$good_line
1e-5,2e-5,3e-5
"
bad_packing extra_column 2 "expected 4" "x,y,z,r
1e-5,2e-5,3e-5,7e-6,9
"
bad_packing negative_radius 3 "radius" "x,y,z,r
$good_line
1e-5,2e-5,3e-5,-7e-6
"
bad_packing zero_radius 2 "radius" "x,y,z,r
1e-5,2e-5,3e-5,0
"
bad_packing nan_coordinate 3 "finite" "x,y,z,r
$good_line
1e-5,nan,3e-5,7e-6
"
bad_packing inf_coordinate 2 "finite" "x,y,z,r
inf,2e-5,3e-5,7e-6
"
bad_packing trailing_text 2 "expected a number" "x,y,z,r
1e-5,2e-5,3e-5,7e-6abc
"
bad_packing empty_file 1 "empty" ""
bad_packing header_only 1 "no spheres" "x,y,z,r
"

# A nonexistent packing names the file.
expect_error "packing that does not exist" "does_not_exist.csv" \
    -- swrc --packing does_not_exist.csv --box "$TINY_BOX" --out run_missing
[[ -e run_missing ]] && fail "a missing packing left a run folder"
# --check reads the packing too.
printf 'x,y,z,r\n%s\n1e-5,2e-5,3e-5,-1e-6\n' "$good_line" >check_negative.csv
expect_error "swrc --check: negative radius" "check_negative.csv:3:" "radius" \
    -- swrc --packing check_negative.csv --check
# Positive control: the good packing passes the same path.
expect_ok "swrc --check: the good packing" swrc --packing tiny.csv --box "$TINY_BOX" --check

finish
