#pragma once
// `dempnm study` and `dempnm run` as functions (issue 11): the paper's whole programme from one
// case.
//   DIR/specimen/   the prepared specimen (or a specimen folder prepared before)
//   DIR/swrc/       its SWRC: primary drainage and main wetting
//   DIR/sensitivity/  the capillary-stress estimate of the coupling's choices (no DEM)
//   DIR/tests/sNNNkPa/  one suction-controlled triaxial test per suction, each a child process
//                   `dempnm triaxial tests/triaxial.toml --specimen ... --suction S --out ...`
//   DIR/summary.json, tables/*.csv, plots/*.png, report.html: χ, the fit, the figures
//                   (lab/study.hpp).
// Tests run as separate processes (`jobs` at a time, each with its own threads): they are
// independent, so the results do not depend on `jobs`. A rerun keeps the finished tests (complete
// summary.json) and restarts the others, which resume from their own checkpoints.
#include "dempnm/core/parameters.hpp"
#include "dempnm/dem/system.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace dempnm::lab {

/// The schema of `dempnm triaxial` (and of a study's [triaxial] stage): the triaxial test and the
/// water coupling.
std::vector<ParamSpec> triaxial_case_schema();
/// The schema of `dempnm study`: prepare, the swrc schema under [swrc.*] (less the keys the study
/// sets from the specimen), triaxial, [study].
std::vector<ParamSpec> study_schema();
/// The schema of `dempnm run`: the study's, with the smaller defaults of a demonstration.
std::vector<ParamSpec> run_schema();

/// Give the SWRC parameters `sw` (swrc schema) the specimen of `s` (its platens and lateral
/// boundary, axis z) and its packing file.
void set_swrc_specimen(ParamSet& sw, const dem::System& s, const std::filesystem::path& packing);

/// What the command line asks of a study besides its case.
struct StudyRequest {
    std::string command = "study"; ///< "study", or "run" (the study on the demonstration case)
    std::string case_path;         ///< the case file ("" for the defaults)
    std::vector<std::string> sets; ///< the --set overrides (repeated by the collection command)
    std::int64_t particles = 0;    ///< `run --particles` when particles_given
    bool particles_given = false;
    std::string out, specimen; ///< the study folder; a prepared specimen folder ("": prepare one)
    int jobs = 0, threads = 0; ///< 0: study.jobs, study.threads_per_test
    bool plan = false, collect = false, quiet = false;
};

/// A validated study: the case, split into its stages' cases.
struct StudySetup {
    StudyRequest request;
    ParamSet params, prepare, swrc, triaxial;
    std::vector<double> suctions;
    int jobs = 1, threads = 1;
};

/// Check the case (`params`, of the request's command's schema) and the request before any work:
/// each stage's section in a case file, the suctions, the stages' parameters, the given
/// specimen. Throws InputError.
StudySetup check_study(const ParamSet& params, const StudyRequest& request);

/// Run the study into `setup.request.out` (required): the stages not yet done, the tests (or,
/// with `plan`, the plan of their commands), the analysis and the outputs. Throws Interrupted on a
/// requested stop (rerun to resume), NumericalError when tests failed (after writing the outputs
/// of the others).
void run_study(const StudySetup& setup);

} // namespace dempnm::lab
