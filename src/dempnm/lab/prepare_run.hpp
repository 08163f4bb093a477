#pragma once
// `dempnm prepare` as a function: a specimen (lab/specimen.hpp) prepared into a run folder with
// its files: packing.csv, specimen.checkpoint, summary.json, curves/preparation.csv and the
// ParaView series. The study's first stage calls the same function.
#include "dempnm/core/parameters.hpp"
#include "dempnm/dem/system.hpp"
#include "dempnm/lab/specimen.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace dempnm::lab {

/// The case of `dempnm prepare`: the specimen and the DEM schemas.
std::vector<ParamSpec> prepare_schema();

/// Validate a prepare case beyond its schema (the grading curve file reads); throws InputError.
void check_prepare_case(const ParamSet& params);

struct PreparedSpecimen {
    dem::System system;
    PreparationReport report;
    bool void_ratio_on_target = true;
};

/// Prepare the specimen of `params` (prepare_schema) into `dir`, which must exist.
PreparedSpecimen prepare_in_folder(const ParamSet& params, const std::filesystem::path& dir,
                                   int threads, bool quiet);

/// The one-line JSON result of `dempnm prepare` (particles, void ratio, stresses, wall time).
std::string prepared_line(const PreparedSpecimen& p);

/// Throws NumericalError when the void ratio missed its target (the specimen is written anyway).
void check_void_ratio_on_target(const PreparedSpecimen& p, const ParamSet& params);

} // namespace dempnm::lab
