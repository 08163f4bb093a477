#pragma once
// Every output file is written to a temporary name beside its final name and renamed when complete,
// so a killed run never leaves a half-written file under the final name.
#include <filesystem>
#include <fstream>
#include <string>

namespace dempnm::io {

class AtomicFile {
  public:
    /// Opens `<path>.tmp.<pid>` for writing (binary); throws InputError if it cannot.
    explicit AtomicFile(std::filesystem::path path);
    /// Removes the temporary if commit() was not called.
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    std::ofstream& stream() { return out_; }
    /// Flush, close and rename to the final name; throws InputError on failure.
    void commit();

  private:
    std::filesystem::path path_;
    std::filesystem::path tmp_;
    std::ofstream out_;
    bool committed_ = false;
};

/// Write `text` to `path` atomically.
void write_text_file(const std::filesystem::path& path, const std::string& text);

/// Create `dir` (and parents) or throw InputError naming it.
void ensure_directory(const std::filesystem::path& dir);

} // namespace dempnm::io
