// The case-file schema of each command, assembled from the schemas of the layers it uses.
#include "commands.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/coupling/coupling_parameters.hpp"
#include "dempnm/lab/localisation.hpp"
#include "dempnm/lab/oedometer.hpp"
#include "dempnm/lab/prepare_run.hpp"
#include "dempnm/lab/study/pipeline.hpp"
#include "dempnm/lab/swrc.hpp"
#include "dempnm/lab/wet_run.hpp"

namespace dempnm::app {

std::vector<std::string> case_commands() {
    return {"run", "prepare", "swrc", "wet", "triaxial", "oedometer", "study", "localisation"};
}

std::vector<ParamSpec> case_schema(const std::string& command) {
    if (command == "run")
        return lab::run_schema();
    if (command == "prepare")
        return lab::prepare_schema();
    if (command == "swrc")
        return lab::swrc_schema();
    if (command == "triaxial")
        return lab::triaxial_case_schema();
    if (command == "oedometer")
        return join_schemas({lab::oedometer_schema(), coupling::coupling_schema()});
    if (command == "wet")
        return lab::wet_schema();
    if (command == "study")
        return lab::study_schema();
    if (command == "localisation")
        return lab::localisation_schema();
    std::string names;
    for (const auto& c : case_commands())
        names += (names.empty() ? "" : ", ") + c;
    throw InputError("print-defaults: unknown command '" + command + "', expected one of " + names);
}

} // namespace dempnm::app
