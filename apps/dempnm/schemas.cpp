// The case-file schema of each command, assembled from the schemas of the layers it uses.
#include "commands.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/coupling/coupling_parameters.hpp"
#include "dempnm/dem/dem_parameters.hpp"
#include "dempnm/lab/oedometer.hpp"
#include "dempnm/lab/specimen.hpp"
#include "dempnm/lab/swrc.hpp"
#include "dempnm/lab/triaxial.hpp"
#include "dempnm/lab/wetting.hpp"

namespace dempnm::app {

std::vector<std::string> case_commands() {
    return {"run", "prepare", "swrc", "wet", "triaxial", "oedometer", "study"};
}

std::vector<ParamSpec> case_schema(const std::string& command) {
    if (command == "run")
        return run_schema();
    if (command == "prepare")
        return join_schemas({lab::specimen_schema(), dem::dem_schema()});
    if (command == "swrc")
        return lab::swrc_schema();
    if (command == "triaxial")
        return join_schemas({lab::triaxial_schema(), coupling::coupling_schema()});
    if (command == "oedometer")
        return join_schemas({lab::oedometer_schema(), coupling::coupling_schema()});
    if (command == "wet")
        return join_schemas({lab::wetting_schema(), coupling::coupling_schema()});
    if (command == "study")
        return study_schema();
    std::string names;
    for (const auto& c : case_commands())
        names += (names.empty() ? "" : ", ") + c;
    throw InputError("print-defaults: unknown command '" + command + "', expected one of " + names);
}

} // namespace dempnm::app
