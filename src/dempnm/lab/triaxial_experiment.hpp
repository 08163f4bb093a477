#pragma once
// The triaxial test as an Experiment (lab/experiment.hpp): its state and its stages (inside
// lab/: triaxial.cpp the script, triaxial_summary.cpp its summary and snapshots).
#include "dempnm/io/vtk.hpp"
#include "dempnm/lab/boundary/membrane.hpp"
#include "dempnm/lab/boundary/specimen_boundary.hpp"
#include "dempnm/lab/experiment.hpp"
#include "dempnm/lab/stages.hpp"
#include "dempnm/lab/triaxial.hpp"

#include <string>
#include <vector>

namespace dempnm::lab::detail {

/// The state that is not in the System, saved inside its checkpoint (and, for older runs, in
/// triaxial.state beside it).
struct ShearState {
    double h0 = 0, v0 = 0, solid_volume = 0, strain_rate = 0, d50 = 0, density = 0;
    std::int64_t shear_start_step = 0, consolidation_steps = 0;
    double next_output = 0, next_checkpoint = 0, next_snapshot = 0;
    double consolidation_seconds = 0;
    TriaxialRow consolidation;
    double consolidation_lw_radial = 0, equilibrium_reached = 0, consolidation_ufr = 0;
    double seating_stress = 0, seating_steps = 0, seating_reached = 0, seating_void_ratio = 0;
    double consolidation_mean_beta = 0;
    double radial_rate = 0, last_cross_section = 0; ///< affine damping reference (shear)
    std::vector<TriaxialRow> rows;
    std::string membrane, water;
    /// The dry consolidation (seating and unloading): the shared file it was read from (empty:
    /// run by this test), and its wall time where it ran [s] (state version 3).
    std::string dry_from;
    double dry_seconds = 0;
};

/// InputError when run.shared_consolidation holds a dry consolidation made for another specimen
/// or other case keys (run.dry_key); nothing when it holds none.
void check_shared_dry(const SpecimenTestRun& run);

class Triaxial final : public Experiment {
  public:
    Triaxial(const TriaxialParams& p, const TriaxialRun& run, WaterCoupling* water);

    std::string name() const override { return "triaxial"; }
    dem::System& system() override { return s_; }
    void begin() override;
    std::vector<Stage> stages() override;
    std::string save_state() override;
    void restore(const std::string& state) override;
    io::JsonObject summary(double seconds) const override;
    bool takes_snapshots() const override { return true; }
    double snapshots_from() const override { return st_.next_snapshot; }
    void snapshot_extra(double strain) override;
    std::string state_file() const override { return "triaxial.state"; }

  private:
    bool membrane() const { return p_.lateral_boundary == "membrane"; }
    void pass_fluid_tension();
    void bind();
    double axial_strain() const { return (st_.h0 - boundary_.height(s_)) / st_.h0; }
    TriaxialRow measure();
    void consolidate();
    EquilibriumReport dry_consolidation(const EquilibriumTarget& target, double seating,
                                        const EquilibriumObserver& observe);
    bool read_shared_dry(EquilibriumReport& eq);
    void write_shared_dry(const EquilibriumReport& eq) const;
    void start_shear();
    void set_damping_reference();
    void follow_radial_rate(std::int64_t steps);
    void write_csv() const;
    void shear();

    const TriaxialParams& p_;
    WaterCoupling* water_;
    dem::System s_;
    Membrane membrane_;
    SpecimenBoundary boundary_;
    ShearState st_;
    std::vector<std::string> paper_differences_;
    io::PvdSeries membrane_series_;
};

} // namespace dempnm::lab::detail
