#pragma once
// Each subcommand lives in its own cmd_<name>.cpp and registers itself here, in main.cpp's table.
#include "dempnm/core/parameters.hpp"
#include "dempnm/dem/system.hpp"
#include "dempnm/lab/localisation.hpp"
#include "dempnm/lab/specimen.hpp"

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace dempnm::app {

void register_print_defaults(CLI::App& app);
void register_run(CLI::App& app);
void register_bench(CLI::App& app);
void register_bench_dem(CLI::App& bench);
void register_bench_pnm(CLI::App& bench);
void register_prepare(CLI::App& app);
void register_swrc(CLI::App& app);
void register_study(CLI::App& app);
void register_wet(CLI::App& app);
void register_triaxial(CLI::App& app);
void register_oedometer(CLI::App& app);
void register_localisation(CLI::App& app);

/// Print the rows of a localisation analysis (cmd_localisation.cpp) as a table.
void print_localisation(const std::vector<lab::LocalisationInterval>& rows);

/// A specimen prepared into a run folder (packing.csv, specimen.checkpoint, summary.json,
/// curves/preparation.csv, ParaView series).
struct PreparedSpecimen {
    dem::System system;
    lab::PreparationReport report;
    bool void_ratio_on_target = true;
};
/// Prepare the specimen of `params` (the prepare schema) into `dir`, which must exist.
PreparedSpecimen prepare_in_folder(const ParamSet& params, const std::filesystem::path& dir,
                                   int threads, bool quiet);

/// The case-file schema of a command that reads TOML ("run", "prepare", "swrc", ...); throws
/// InputError for an unknown command name.
std::vector<ParamSpec> case_schema(const std::string& command);
/// The commands that read case files, for messages.
std::vector<std::string> case_commands();
/// The schema of `dempnm run`: the prepare schema and the swrc schema under [swrc.*].
std::vector<ParamSpec> run_schema();
/// The schema of `dempnm study`: prepare, the swrc schema under [swrc.*], triaxial, [study].
std::vector<ParamSpec> study_schema();

/// Give the SWRC parameters `sw` (swrc schema) the specimen of `s` (its platens and lateral
/// boundary, axis z) and its packing file.
void set_swrc_specimen(ParamSet& sw, const dem::System& s, const std::filesystem::path& packing);

} // namespace dempnm::app
