#include "dempnm/lab/run_folder.hpp"

#include "dempnm/core/parallel.hpp"
#include "dempnm/io/atomic_file.hpp"

namespace dempnm::lab {

void start_run_folder(const std::filesystem::path& dir, const ParamSet& params,
                      const std::string& command, int threads) {
    io::ensure_directory(dir);
    std::string text = "# dempnm 0.1.0, command '" + command + "', " + std::to_string(threads) +
                       " thread(s). The resolved case: rerun with\n#   dempnm " + command +
                       " run.toml\n";
    text += params.to_toml();
    io::write_text_file(dir / "run.toml", text);
}

int use_threads(int requested) {
    if (requested > 0)
        set_thread_count(requested);
    return thread_count();
}

} // namespace dempnm::lab
