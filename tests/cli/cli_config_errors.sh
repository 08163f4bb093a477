#!/usr/bin/env bash
# Case-file and command-line errors of `dempnm prepare` and `dempnm swrc` (README: "an unknown key,
# a wrong type or an out-of-range value is an error that names the file, the line, the key and the
# allowed range"): a non-zero exit, a message naming what was wrong, and no run folder left behind.
source "$(dirname "$0")/lib/common.bash" "$@"

cd "$WORK" || exit 1
write_tiny_packing tiny.csv

# --- dempnm prepare -----------------------------------------------------------------------------
printf '# a typo in a key\n[specimen]\nparticels = 500\n' >unknown_key.toml
expect_error "prepare: unknown key" "unknown_key.toml:3" "specimen.particels" "specimen.particles" \
    -- prepare unknown_key.toml --out run_unknown
printf '[specimen]\nseed = 3\n\n[compression]\ntarget_void_ratio = 7.5\n' >out_of_range.toml
expect_error "prepare: out-of-range value" "out_of_range.toml:5" "compression.target_void_ratio" \
    "7.5" "[0.0, 5.0]" -- prepare out_of_range.toml --out run_range
printf '[specimen]\nparticles = 5\n' >too_few.toml
expect_error "prepare: out-of-range integer" "too_few.toml:2" "specimen.particles" \
    "[10, 10000000]" -- prepare too_few.toml --out run_few
printf '[specimen]\nmould = "sphere"\n' >bad_choice.toml
expect_error "prepare: value not among the choices" "bad_choice.toml:2" "specimen.mould" \
    "sphere" '"cylinder", "box"' -- prepare bad_choice.toml --out run_choice
printf '[specimen]\nparticles = "many"\n' >wrong_type.toml
expect_error "prepare: wrong type (string for an integer)" "wrong_type.toml:2" \
    "specimen.particles" "integer" -- prepare wrong_type.toml --out run_type
printf '[specimen]\nparticles = 2000.5\n' >wrong_type2.toml
expect_error "prepare: wrong type (float for an integer)" "wrong_type2.toml:2" \
    "specimen.particles" "integer" -- prepare wrong_type2.toml --out run_type2
printf '[contact]\nfriction = "high"\n' >wrong_type3.toml
expect_error "prepare: wrong type (string for a number)" "wrong_type3.toml:2" "contact.friction" \
    "number" -- prepare wrong_type3.toml --out run_type3
printf '[specimen]\nparticles = 500\nseed = \n' >syntax.toml
expect_error "prepare: TOML syntax error" "syntax.toml:3" -- prepare syntax.toml --out run_syntax
printf '[specimen]\nd_min = 3e-5\nd_max = 2e-5\n' >inconsistent.toml
expect_error "prepare: d_min > d_max" "specimen.d_min" "specimen.d_max" \
    -- prepare inconsistent.toml --out run_inconsistent
expect_error "prepare: nonexistent case file" "no_such_case.toml" \
    -- prepare no_such_case.toml --out run_missing
expect_error "prepare: --particles 0" "--particles" "specimen.particles" "[10, 10000000]" \
    -- prepare --particles 0 --out run_zero
expect_error "prepare: --particles -5" "--particles" "[10, 10000000]" \
    -- prepare --particles -5 --out run_negative
expect_error "prepare: --particles not a number" "--particles" \
    -- prepare --particles lots --out run_nan
expect_error "run: --particles 0" "--particles" "[10, 10000000]" -- run --particles 0 --out run_run0
# The same errors through --check, which validates without running.
expect_error "prepare --check: unknown key" "unknown_key.toml:3" "specimen.particels" \
    -- prepare unknown_key.toml --check
expect_error "prepare --check: --particles 0" "--particles" -- prepare --particles 0 --check
# Positive controls: the checks above fail for the reason named, not for another one.
printf '[specimen]\nparticles = 500\nmould = "box"\n\n[compression]\ntarget_void_ratio = 0.7\n' >good.toml
expect_ok "prepare --check: a valid case" prepare good.toml --check
expect_ok "prepare --check: a valid --particles" prepare good.toml --particles 10 --check
expect_error "prepare: --out is required without --check" "--out" -- prepare good.toml

# --- dempnm swrc --------------------------------------------------------------------------------
printf '[fluid]\nsurface_tensoin = 0.07\n' >swrc_unknown.toml
expect_error "swrc: unknown key" "swrc_unknown.toml:2" "fluid.surface_tensoin" \
    "fluid.surface_tension" -- swrc swrc_unknown.toml --packing tiny.csv --box "$TINY_BOX" \
    --out run_swrc_unknown
printf '[fluid]\ncontact_angle_deg = 95.0\n' >swrc_range.toml
expect_error "swrc: out-of-range value" "swrc_range.toml:2" "fluid.contact_angle_deg" "95" \
    "[0.0, 89.0]" -- swrc swrc_range.toml --packing tiny.csv --out run_swrc_range
printf '[network]\nentry_pressure = "young-laplace"\n' >swrc_choice.toml
expect_error "swrc: value not among the choices" "swrc_choice.toml:2" "network.entry_pressure" \
    '"msp", "inscribed"' -- swrc swrc_choice.toml --packing tiny.csv --out run_swrc_choice
printf '[invasion]\ntrapping = 1\n' >swrc_type.toml
expect_error "swrc: wrong type (integer for a flag)" "swrc_type.toml:2" "invasion.trapping" \
    "true or false" -- swrc swrc_type.toml --packing tiny.csv --out run_swrc_type
printf '[fluid]\nsurface_tension = "water"\n' >swrc_type2.toml
expect_error "swrc: wrong type (string for a number)" "swrc_type2.toml:2" \
    "fluid.surface_tension" "number" -- swrc swrc_type2.toml --packing tiny.csv --out run_swrc_type2
expect_error "swrc: nonexistent case file" "no_such_case.toml" \
    -- swrc no_such_case.toml --packing tiny.csv --out run_swrc_missing
expect_error "swrc: nonexistent packing file" "no_such_packing.csv" \
    -- swrc --packing no_such_packing.csv --out run_swrc_nopacking
expect_error "swrc: no packing at all" "packing" -- swrc --out run_swrc_none
expect_error "swrc: --box with 5 numbers" "specimen.box" "expected 6" \
    -- swrc --packing tiny.csv --box 0,0,0,1,1 --out run_swrc_box
expect_error "swrc: --contact-angle out of range" "--contact-angle" "fluid.contact_angle_deg" \
    "[0.0, 89.0]" -- swrc --packing tiny.csv --contact-angle 120 --out run_swrc_angle
expect_error "swrc: negative suction" "path.suctions" \
    -- swrc --packing tiny.csv --suctions 1000,-5 --out run_swrc_suction
expect_error "swrc --check: unknown key" "swrc_unknown.toml:2" "fluid.surface_tensoin" \
    -- swrc swrc_unknown.toml --packing tiny.csv --check
expect_ok "swrc --check: a valid case" swrc --packing tiny.csv --box "$TINY_BOX" --check

# triaxial: --set like every case-reading command, and a suction must be a finite number >= 0.
# (No specimen is needed: these are refused before it is read.)
expect_error "triaxial: --suction inf" "--suction inf" "finite" \
    -- triaxial --specimen nowhere --suction inf --out run_tx_inf
expect_error "triaxial: --suction nan" "--suction" "finite" \
    -- triaxial --specimen nowhere --suction nan --out run_tx_nan
expect_error "triaxial --set: out of range" "--set triaxial.stiffness_scale=2" "[1e-04, 1.0]" \
    -- triaxial --specimen nowhere --set triaxial.stiffness_scale=2 --out run_tx_scale
expect_error "triaxial --set: unknown key" "unknown parameter 'triaxial.stiffnes_scale'" \
    -- triaxial --specimen nowhere --set triaxial.stiffnes_scale=0.1 --out run_tx_key

# --- numbers on the command line: finite and in range, on every command ------------------------
# Each error names the option (or the --set item), the value found and what was expected.
mkdir -p tx_run
expect_error "localisation --set: out of range" "--set localisation.radius=20" "localisation.radius" \
    "[1.0, 10.0]" -- localisation --run tx_run --set localisation.radius=20 --check
expect_error "localisation --set: not finite" "--set localisation.window=inf" "localisation.window" \
    -- localisation --run tx_run --set localisation.window=inf --check
expect_error "localisation --set: unknown key" "unknown parameter 'localisation.radiuss'" \
    -- localisation --run tx_run --set localisation.radiuss=2 --check
expect_error "localisation --radius nan (an alias of localisation.radius)" "--radius" \
    "localisation.radius" "nan" -- localisation --run tx_run --radius nan --check
expect_error "localisation --critical-window 0" "--critical-window" "localisation.critical_window" \
    "[1e-04, 1.0]" -- localisation --run tx_run --critical-window 0 --check
expect_ok "localisation --set: a valid value" localisation --run tx_run --set localisation.radius=2 \
    --window 8 --check
run print-defaults localisation
[[ $RC -eq 0 && $OUT == *"radius = 1.75"* ]] || fail "print-defaults localisation: $OUT"
expect_error "bench dem --squeeze nan" "--squeeze" "'nan'" "finite number in [0, 0.1]" \
    -- bench dem --squeeze nan
expect_error "bench dem --capillary inf" "--capillary" "'inf'" "finite" -- bench dem --capillary inf
expect_error "bench dem --steps 0" "--steps" "'0'" "whole number in [1, inf]" -- bench dem --steps 0
expect_error "bench dem --set: not finite" "--set contact.friction=inf" "contact.friction" \
    "[0.0, 10.0]" -- bench dem --packing tiny.csv --set contact.friction=inf
expect_error "bench pnm --porosity 2" "--porosity" "'2'" "[0.3, 0.9]" -- bench pnm --porosity 2
expect_error "bench pnm --repeat 0" "--repeat" "[1, 1000]" -- bench pnm --repeat 0
expect_error "bench pnm --set: not a choice" "--set network.entry_pressure=young" \
    '"msp", "inscribed"' -- bench pnm --packing tiny.csv --set network.entry_pressure=young
expect_error "wet --suction nan (an alias of wetting.suction)" "--suction" "wetting.suction" "nan" \
    -- wet --specimen nowhere --suction nan --out run_wet_nan
expect_error "wet --suction -1" "--suction" "wetting.suction" "-1" \
    -- wet --specimen nowhere --suction -1 --out run_wet_neg
expect_error "swrc --contact-angle nan" "--contact-angle" "fluid.contact_angle_deg" "nan" \
    -- swrc --packing tiny.csv --contact-angle nan --out run_swrc_nan
expect_error "swrc --surface-tension inf" "--surface-tension" "fluid.surface_tension" \
    -- swrc --packing tiny.csv --surface-tension inf --out run_swrc_inf
expect_error "swrc --vtk-steps 1.5" "--vtk-steps" "output.vtk_steps" \
    -- swrc --packing tiny.csv --vtk-steps 1.5 --out run_swrc_vtk
expect_error "prepare --set: nan" "--set contact.friction=nan" "contact.friction" \
    -- prepare --set contact.friction=nan --out run_prep_nan
expect_error "prepare --threads -1" "--threads" "'-1'" "[0, 4096]" -- prepare --threads -1 --check
expect_error "prepare --seed -3" "--seed" "'-3'" -- prepare --seed -3 --check
expect_error "study --jobs 0" "--jobs" "'0'" "[1, inf]" -- study --jobs 0 --check
expect_error "study --set: inf" "--set study.fit_min_suction=inf" "study.fit_min_suction" \
    -- study --set study.fit_min_suction=inf --check
expect_error "triaxial --threads x" "--threads" "'x'" -- triaxial --specimen nowhere --threads x --check

# No failed command may leave a run folder (validation comes before anything is written).
for d in run_*; do
    [[ -e $d ]] && fail "a failed command left the run folder '$d'"
done

finish
