// dempnm print-defaults [COMMAND]: every parameter of a command's case file with its unit, range and
// default, as a valid TOML case file.
#include "commands.hpp"

#include <cstdio>

namespace dempnm::app {

void register_print_defaults(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "print-defaults", "Print every parameter (unit, allowed range, default) as a case file");
    auto command = std::make_shared<std::string>("run");
    std::string names;
    for (const auto& c : case_commands()) names += (names.empty() ? "" : ", ") + c;
    cmd->add_option("command", *command, "Command whose case file to print (" + names + ")")
        ->capture_default_str();
    cmd->callback([command] {
        const ParamSet params(case_schema(*command));
        std::fputs(params.to_toml().c_str(), stdout);
    });
}

} // namespace dempnm::app
