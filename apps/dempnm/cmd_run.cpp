// dempnm run [case.toml] --out DIR: the main job, the paper's study (dempnm study, docs/study.md)
// on a demonstration case that finishes in minutes on two cores: a smaller specimen, fewer
// suctions, a faster shear (see run_schema for what is reduced). The options are the study's.
#include "commands.hpp"
#include "dempnm/lab/study.hpp"

namespace dempnm::app {

void set_swrc_specimen(ParamSet& sw, const dem::System& s, const std::filesystem::path& packing) {
    if (!s.cylinders.empty())
        sw.set_numbers("specimen.cylinder",
                       {s.cylinders[0].cx, s.cylinders[0].cy, s.cylinders[0].radius,
                        s.planes[0].point.z(), s.planes[1].point.z()},
                       "specimen");
    else
        sw.set_numbers("specimen.box",
                       {s.planes[2].point.x(), s.planes[4].point.y(), s.planes[0].point.z(),
                        s.planes[3].point.x(), s.planes[5].point.y(), s.planes[1].point.z()},
                       "specimen");
    sw.set_text("specimen.axis", "z", "specimen");
    sw.set_text("packing.file", packing.string(), "specimen");
}

/// The demonstration case: the study's schema with smaller defaults. What is reduced against the
/// paper's study (20,258 spheres; 0–100 kPa in 9 tests; I = 1e-3; 20 % strain): 2,000 spheres,
/// 6 suctions (0–60 kPa), I = 5e-3, 4 % axial strain (critical state over the last 1 %), and each
/// consolidation stage capped at 60,000 steps.
std::vector<ParamSpec> run_schema() {
    std::vector<ParamSpec> out = study_schema();
    for (auto& spec : out) {
        if (spec.key == "specimen.particles")
            spec.default_number = 2000; // a demonstration size
        else if (spec.key == "study.suctions")
            spec.default_list = {0, 10e3, 20e3, 30e3, 40e3, 60e3};
        else if (spec.key == "study.jobs")
            spec.default_number = 2; // two cores
        else if (spec.key == "triaxial.inertial_number")
            spec.default_number = 5e-3; // 5 × the paper-grade 1e-3: a faster shear
        else if (spec.key == "triaxial.axial_strain_target")
            spec.default_number = 0.04; // to the peak and past it, not to 20 %
        else if (spec.key == "triaxial.critical_window")
            spec.default_number = 0.01;
        else if (spec.key == "triaxial.consolidation_max_steps")
            // At 2,000 spheres the membrane comes to rest in about 43,000 steps of seating at the
            // preparation stress and 47,000 of unloading to sigma_3; the cap bounds a slow stage.
            spec.default_number = 60000;
    }
    return out;
}

} // namespace dempnm::app
