// libFuzzer target: the TOML case-file reader (io/config) against the schemas of `dempnm
// prepare` (DEM contact parameters and specimen preparation), then the specimen parameters'
// own checks (lab/specimen specimen_params). Any input either reads, with every value inside its
// schema range, or is rejected with one InputError naming the file ("fuzz.toml"). Anything else
// (a crash, another exception, a hang) is a finding.
#include "dempnm/core/error.hpp"
#include "dempnm/core/parameters.hpp"
#include "dempnm/dem/dem_parameters.hpp"
#include "dempnm/io/config.hpp"
#include "dempnm/lab/specimen.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

std::vector<dempnm::ParamSpec> schema() {
    std::vector<dempnm::ParamSpec> s = dempnm::dem::dem_schema();
    const auto sp = dempnm::lab::specimen_schema();
    s.insert(s.end(), sp.begin(), sp.end());
    s.push_back(dempnm::bool_param("output.plots", true, "a boolean, for the reader's bool path"));
    return s;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const std::vector<dempnm::ParamSpec> specs = schema();
    const std::string text(reinterpret_cast<const char*>(data), size);
    dempnm::ParamSet p(specs);
    try {
        dempnm::io::read_case_text(text, "fuzz.toml", p);
        for (const auto& spec : specs) {
            if (spec.kind == dempnm::ParamKind::number) {
                const double v = p.number(spec.key);
                if (!std::isfinite(v) || v < spec.min || v > spec.max)
                    std::abort();
            } else if (spec.kind == dempnm::ParamKind::integer) {
                const auto v = static_cast<double>(p.integer(spec.key));
                if (v < spec.min || v > spec.max)
                    std::abort();
            }
        }
        (void)dempnm::lab::specimen_params(p);
    } catch (const dempnm::InputError& e) {
        const std::string msg = e.what();
        if (msg.empty())
            std::abort();
    }
    return 0;
}
