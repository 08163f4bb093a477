#include "commands.hpp"

namespace dempnm::app {
void register_run(CLI::App& app) { app.add_subcommand("run", "Run the main job (placeholder)"); }
} // namespace dempnm::app
