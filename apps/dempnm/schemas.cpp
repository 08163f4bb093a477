// The case-file schema of each command, assembled from the schemas of the layers it uses.
#include "commands.hpp"
#include "dempnm/core/error.hpp"

namespace dempnm::app {

std::vector<std::string> case_commands() { return {"run"}; }

std::vector<ParamSpec> case_schema(const std::string& command) {
    if (command == "run") return {};
    std::string names;
    for (const auto& c : case_commands()) names += (names.empty() ? "" : ", ") + c;
    throw InputError("print-defaults: unknown command '" + command + "', expected one of " + names);
}

} // namespace dempnm::app
