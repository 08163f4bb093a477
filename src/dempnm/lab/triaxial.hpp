#pragma once
// Drained triaxial compression (issue 10, model-brief §5): from a prepared specimen, isotropic
// unloading to the confining stress σ3 with the top platen servo-controlled and the lateral
// boundary (membrane, or the rigid mould servo-controlled) at σ3, equilibrium, then shear with
// the bottom platen fixed and the top platen moving at a constant speed ε̇ H0 until the axial
// strain target, σ3 held by the lateral boundary. The strain rate comes from the inertial number
// I = ε̇ d50 sqrt(ρ_inertial / σ3) unless given. Measures (compression positive): ε_a = (H0 − H)/H0,
// ε_v = (V0 − V)/V0 from the boundary's volume, σ1 = mean platen force / (V/H), q = σ1 − σ3,
// p = (σ1 + 2σ3)/3, the Love–Weber contact stress (pairs, walls and the membrane forces at the
// particle surfaces) and its capillary part, coordination numbers and the fabric anisotropy
// a = (15/2) sqrt(3/2 φ':φ') sign(φ'_zz) of the contact normals' tensor φ = <n ⊗ n> (Ouadfel &
// Rothenburg 2001; second-order Fourier fit of the normals' distribution).
// Peak (largest q), critical state (means over the last `critical_window` of strain), the largest
// dilatancy −dε_v/dε_a (least-squares slope over a sliding window of 1 % strain).
// Friction angles from the boundary (net) stresses: sin φ′ = (σ1 − σ3)/(σ1 + σ3).
#include "dempnm/core/parameters.hpp"
#include "dempnm/dem/system.hpp"
#include "dempnm/io/json.hpp"
#include "dempnm/io/table.hpp"
#include "dempnm/lab/boundary/membrane.hpp"
#include "dempnm/lab/specimen_test.hpp"

#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace dempnm::lab {

/// Water in the specimen at constant suction (issue 9 implements it in lab/wetting.*). The
/// triaxial driver calls it; a dry test passes nullptr.
class WaterCoupling {
  public:
    virtual ~WaterCoupling() = default;
    /// Drain the network of the current packing to the suction and install the capillary forces
    /// in `s` (called once after isotropic unloading, before the wetting relaxation).
    virtual void attach(dem::System& s) = 0;
    /// Called after every chunk of steps; re-extracts the network when the update policy says so.
    virtual void after_chunk(dem::System& s, double axial_strain) = 0;
    /// Capillary part of the Love–Weber stress of the pair forces, tension positive, over
    /// `volume` [Pa] (what the pair forces hold beyond the contact forces).
    virtual Mat3 capillary_stress(const dem::System& s, double volume) const = 0;
    /// The water's whole stress, tension positive [Pa]: capillary_stress for forces at contacts;
    /// the pore water's (pressure, menisci, the pull on the boundary) for the pore-pressure model.
    virtual Mat3 water_stress(const dem::System& s, double volume) const {
        return capillary_stress(s, volume);
    }
    virtual double suction() const = 0;
    virtual double degree_of_saturation() const = 0;
    /// Mean β over the particles (Eq. 2) of the last network update.
    virtual double mean_beta() const = 0;
    /// Extra summary fields (network updates, their cost, mean beta...).
    virtual void report(io::JsonObject& into) const = 0;
    /// State for checkpoints (opaque bytes) and its restore.
    virtual std::string save_state() const = 0;
    virtual void load_state(const std::string& bytes, dem::System& s) = 0;
    /// The water's tension on the lateral boundary [Pa] for a flexible membrane to transmit (the
    /// pore-pressure model; 0 otherwise).
    virtual double lateral_fluid_tension() const { return 0.0; }
};

struct TriaxialParams {
    /// "quasi-static" (the defaults below) or "paper": the settings of the paper's PFC3D test
    /// (paper_preset(): α = 0.7 on the particle velocity in shear, σ3 = 10 kPa, membrane).
    std::string preset = "quasi-static";
    double confining_stress = 10e3; ///< σ3 [Pa]
    double axial_strain_target = 0.20;
    double inertial_number = 1e-3;
    double strain_rate = 0.0;                  ///< [1/s]; 0 = from the inertial number
    std::string lateral_boundary = "membrane"; ///< "membrane" | "cylinder"
    double critical_window = 0.05;             ///< of strain
    double peak_window = 0.005;                ///< peak = largest mean of q over this much strain
    /// "affine": in shear, local damping acts on the velocity relative to the specimen's affine
    /// deformation field (dem::IntegratorParams::damping_strain_rate); "rest": on the velocity.
    std::string damping_reference = "affine";
    double shear_local_damping = 0.05; ///< α during the shear; < 0: the specimen's
    double stiffness_scale = 1.0;      ///< contact stiffnesses × this from the start
    double output_strain_interval = 0.002;
    double checkpoint_strain_interval = 0.01;
    double snapshot_strain_interval = 0.02;        ///< ParaView snapshots (0 = start and end only)
    double stress_tolerance = 0.02;                ///< consolidation: |σ − σ3| ≤ this × σ3
    double unbalanced_force_ratio = 5e-3;          ///< consolidation equilibrium
    double max_servo_strain_rate = 200.0;          ///< [1/s]
    std::int64_t consolidation_max_steps = 300000; ///< then shear anyway (reported)
    std::int64_t chunk = 200;                      ///< steps between measurements
    std::int64_t max_steps = 100000000;            ///< whole test (consolidation + shear)
    MembraneParams membrane;
};

std::vector<ParamSpec> triaxial_schema();
/// The parameters of the case; with triaxial.preset = "paper" the keys of paper_preset() take the
/// paper's values, and a case that sets one of them to another value is refused (InputError).
TriaxialParams triaxial_params(const ParamSet& p);

/// The triaxial keys that the "paper" preset fixes, with their values as TOML text: the shear's
/// local damping α = 0.7 acting on the particle velocity (PFC's local damping; paper Table 1,
/// model-brief §0), σ3 = 10 kPa, the flexible membrane. The specimen's own parameters (μ = 0.5,
/// kn/ks = 1.5, E* = 70 GPa, wall kn = 1 MN/m, frictionless platens, ρ = 2710 kg/m³, α = 0.7 in
/// consolidation) come from `dempnm prepare`; summary.json says which of them differ.
std::vector<std::pair<std::string, std::string>> paper_preset();
/// With triaxial.preset = "paper", set the keys of paper_preset() in `p` (so that run.toml
/// records them); throws InputError if the case set one of them to another value.
void apply_triaxial_preset(ParamSet& p);

/// The specimen parameters that differ from the paper's ("key = value (paper: value)"), empty
/// when all match.
std::vector<std::string> paper_specimen_differences(const dem::System& specimen);

/// One row of triaxial.csv (the contract's columns).
struct TriaxialRow {
    std::int64_t step = 0;
    double axial_strain = 0, volumetric_strain = 0, void_ratio = 0, deviator_stress = 0,
           mean_stress = 0, axial_stress = 0, radial_stress = 0, contact_axial_stress = 0,
           contact_radial_stress = 0, capillary_axial_stress = 0, capillary_radial_stress = 0,
           degree_of_saturation = 0, coordination = 0, mechanical_coordination = 0,
           fabric_anisotropy = 0, inertial_number = 0;
};
/// The stress partition of a row: the largest of |b − (c + w)| / |b| over the axial and the
/// radial direction, b the net boundary stress (platens; mould, walls or the membrane's net
/// lateral stress), c the contact stress and w the water's (capillary_*: the capillary pairs,
/// or the pore water's pressure, menisci and pull on the boundary). 0 at equilibrium; a
/// boundary term the stress measures miss shows up here (docs/coupling.md).
double stress_partition_error(const TriaxialRow& r);
/// The columns of triaxial.csv: its header, its rows and their read-back.
const io::Table<TriaxialRow>& triaxial_table();
std::string triaxial_csv_header();
std::string triaxial_csv_row(const TriaxialRow& r);

/// Peak, critical state and dilatancy of a curve (rows in strain order). The peak is the largest
/// mean of q over a window of `peak_window` axial strain centred on a row (the rows within
/// ± peak_window / 2; every field of `peak` is that window's mean): the raw largest row of a
/// fluctuating q overstates the strength by about the noise (on 500 spheres at I = 2.5e-3 by
/// 15 kPa on 48). peak_window = 0 gives the raw largest row, which is always in `raw_peak`.
/// The critical state is the mean over the last `critical_window` of axial strain.
struct TriaxialFigures {
    TriaxialRow peak, raw_peak, critical; ///< peak, critical: means over their windows
    double peak_friction_deg = 0, critical_friction_deg = 0, max_dilatancy = 0;
    int peak_rows = 0; ///< rows in the peak's window
};
TriaxialFigures triaxial_figures(const std::vector<TriaxialRow>& rows, double critical_window,
                                 double peak_window);

/// What the command line gives besides the case file.
using TriaxialRun = SpecimenTestRun;

/// Everything is validated (specimen checkpoint, parameters, the strain target against the
/// specimen's height) before `out_dir` is created; an existing triaxial.checkpoint in `out_dir`
/// is resumed. Writes triaxial.csv, summary.json, triaxial.checkpoint + triaxial.state, the
/// ParaView series; returns the summary. `water` may be nullptr (dry).
io::JsonObject run_triaxial(const TriaxialParams& p, const TriaxialRun& run, WaterCoupling* water);

/// What a triaxial test's dry consolidation depends on: a line naming the specimen (the size and
/// FNV-1a 64 hash of `specimen_dir`/specimen.checkpoint), then "key = value" for every parameter
/// of `params` outside the water coupling's [coupling] section (the water attaches after it).
/// So the tests of a study, one case at several suctions, share it
/// (SpecimenTestRun::shared_consolidation, SpecimenTestRun::dry_key).
std::string dry_consolidation_key(const ParamSet& params,
                                  const std::filesystem::path& specimen_dir);

/// Check the inputs only (what --check does): throws InputError on the first problem.
void check_triaxial(const TriaxialParams& p, const TriaxialRun& run);

} // namespace dempnm::lab
