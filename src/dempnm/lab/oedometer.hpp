#pragma once
// Constant-suction oedometer (K0 compression) test (issue 19): from a prepared specimen in its
// cylindrical mould, isotropic unloading (or loading) to the seating stress with the top platen
// and the mould servo-controlled (the triaxial's consolidation stage, lab/stages.hpp), optionally
// wetting at the suction s, then one-dimensional compression: the mould held fixed (no lateral
// strain), the bottom platen fixed, the top platen moving down at a constant speed ε̇ H0 (ε̇ from
// the inertial number I = ε̇ d50 sqrt(ρ_inertial / σ_seat) unless given) until the axial-strain
// or the vertical-stress target; then the platen held until the unbalanced-force ratio is low
// (the loading end at rest), then optionally unloading at the same speed to a stress. Measures
// (compression positive): σ_v the mean of the two platens' stresses, σ_h the mould's stress from
// its forces on the particles (measured, not set), K0 = σ_h/σ_v, the void ratio, the Love–Weber
// contact stress and the water's part. Figures: K0 at the loading end (mean over the last
// `k0_window` of the loading's strain), the constrained modulus M = dσ_v/dε_a there, the
// compression index C_c = −de/dlog10 σ_v over the virgin range (σ_v above the largest stress the
// specimen carried before: its preparation's and the seating stress), the swelling index of the
// unloading.
#include "dempnm/core/parameters.hpp"
#include "dempnm/io/json.hpp"
#include "dempnm/lab/triaxial.hpp" // WaterCoupling

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace dempnm::lab {

struct OedometerParams {
    double seating_stress = 10e3;         ///< isotropic stress before the loading [Pa]
    double axial_strain_target = 0.05;    ///< the loading ends here ...
    double vertical_stress_target = 4e6;  ///< ... or at this σ_v [Pa] (0 = strain only)
    double unload_stress = 0.0;           ///< unload to this σ_v [Pa] (0 = no unloading)
    double inertial_number = 1e-3;        ///< I at the seating stress
    double strain_rate = 0.0;             ///< [1/s]; 0 = from the inertial number
    double local_damping = 0.05;          ///< α relative to the affine field; < 0: specimen's
    double stiffness_scale = 1.0;         ///< contact stiffnesses × this from the start
    double k0_window = 0.2;               ///< fraction of the loading's strain
    double output_strain_interval = 1e-3; ///< a row at least every this much strain ...
    double output_stress_ratio = 1.05;    ///< ... and when σ_v changed by this factor
    double checkpoint_strain_interval = 5e-4;
    double stress_tolerance = 0.02;        ///< seating: |σ − σ_seat| ≤ this × σ_seat
    double unbalanced_force_ratio = 5e-3;  ///< seating and loading-end equilibrium
    double max_servo_strain_rate = 200.0;  ///< [1/s]
    std::int64_t stage_max_steps = 300000; ///< seating, wetting, holding: each ends after this
    std::int64_t chunk = 100;
    std::int64_t max_steps = 100000000;
};

std::vector<ParamSpec> oedometer_schema();
OedometerParams oedometer_params(const ParamSet& p);

/// One row of oedometer.csv. branch: 0 loading, 1 the loading end at rest, 2 unloading. The
/// force balance error is |F_top + F_bottom + F_mould| / |F_top| of the walls' force resultants
/// (0 at rest: the particles carry no net force).
struct OedometerRow {
    std::int64_t step = 0;
    double branch = 0, axial_strain = 0, vertical_stress = 0, top_stress = 0, bottom_stress = 0,
           horizontal_stress = 0, k0 = 0, void_ratio = 0, contact_vertical_stress = 0,
           contact_horizontal_stress = 0, water_vertical_stress = 0, water_horizontal_stress = 0,
           degree_of_saturation = 0, coordination = 0, mechanical_coordination = 0,
           unbalanced_force_ratio = 0, force_balance_error = 0, lateral_strain = 0,
           inertial_number = 0;
};
/// The columns of oedometer.csv after `step`: one list gives the header, the rows and the means.
struct OedometerColumn {
    const char* name;
    double OedometerRow::*field;
};
const std::vector<OedometerColumn>& oedometer_columns();
std::string oedometer_csv_header();
std::string oedometer_csv_row(const OedometerRow& r);

struct OedometerFigures {
    double k0 = 0, constrained_modulus = 0; ///< over the loading's last k0_window of strain
    int k0_rows = 0;
    double compression_index = 0; ///< NaN with fewer than 3 virgin rows
    int virgin_rows = 0;
    double swelling_index = 0; ///< −de/dlog10 σ_v of the unloading (NaN without one)
};
/// The figures of a curve (rows in test order): `virgin_from` is the σ_v where the virgin range
/// begins [Pa].
OedometerFigures oedometer_figures(const std::vector<OedometerRow>& rows, double k0_window,
                                   double virgin_from);

using OedometerRun = SpecimenTestRun; // lab/specimen_test.hpp

/// Check the inputs only (--check): a cylindrical specimen checkpoint, the targets against it.
void check_oedometer(const OedometerParams& p, const OedometerRun& run);
/// Run (or resume, from oedometer.checkpoint in out_dir) the test; writes oedometer.csv,
/// summary.json, oedometer.checkpoint; returns the summary. `water` may be nullptr (dry).
io::JsonObject run_oedometer(const OedometerParams& p, const OedometerRun& run,
                             WaterCoupling* water);

} // namespace dempnm::lab
