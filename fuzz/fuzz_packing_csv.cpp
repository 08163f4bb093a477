// libFuzzer target: the packing CSV reader (io/packing_csv). Any input either reads (and then
// every radius is positive and finite and every coordinate finite) or is rejected with an
// InputError whose message names the file and a line ("fuzz.csv:N: ..."). Anything else (a crash,
// another exception, a hang) is a finding.
#include "dempnm/core/error.hpp"
#include "dempnm/io/packing_csv.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    try {
        const dempnm::io::Packing p = dempnm::io::read_packing_csv(in, "fuzz.csv");
        if (p.size() == 0 || p.centres.size() != p.size())
            std::abort();
        for (std::size_t i = 0; i < p.size(); ++i)
            if (!(p.radii[i] > 0.0) || !std::isfinite(p.radii[i]) || !p.centres[i].allFinite())
                std::abort();
        for (const auto& col : p.extra_values)
            if (col.size() != p.size())
                std::abort();
    } catch (const dempnm::InputError& e) {
        const std::string msg = e.what();
        if (msg.rfind("fuzz.csv:", 0) != 0) {
            std::fprintf(stderr, "rejection without file:line: %s\n", msg.c_str());
            std::abort();
        }
    }
    return 0;
}
