#pragma once
// Each subcommand lives in its own cmd_<name>.cpp and registers itself here, in cli.cpp's table;
// it parses its options and calls one function of lab/.
#include "dempnm/core/parameters.hpp"
#include "dempnm/lab/localisation.hpp"

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace dempnm::app {

void register_print_defaults(CLI::App& app);
void register_run(CLI::App& app);
void register_bench(CLI::App& app);
void register_bench_dem(CLI::App& bench);
void register_bench_pnm(CLI::App& bench);
void register_bench_cores(CLI::App& bench);
void register_prepare(CLI::App& app);
void register_swrc(CLI::App& app);
void register_study(CLI::App& app);
void register_wet(CLI::App& app);
void register_triaxial(CLI::App& app);
void register_oedometer(CLI::App& app);
void register_localisation(CLI::App& app);

/// Print the rows of a localisation analysis (cmd_localisation.cpp) as a table.
void print_localisation(const std::vector<lab::LocalisationInterval>& rows);

/// The case-file schema of a command that reads TOML ("run", "prepare", "swrc", ...); throws
/// InputError for an unknown command name.
std::vector<ParamSpec> case_schema(const std::string& command);
/// The commands that read case files, for messages.
std::vector<std::string> case_commands();

} // namespace dempnm::app
