#include "dempnm/lab/swrc_run.hpp"

#include "dempnm/core/error.hpp"
#include "dempnm/io/packing_csv.hpp"
#include "dempnm/lab/run_folder.hpp"
#include "dempnm/lab/swrc.hpp"

#include <cstdio>

namespace dempnm::lab {
namespace {

void print_figures(const SwrcResult& r, const std::filesystem::path& dir) {
    const auto& a = r.analysis;
    std::fprintf(stderr,
                 "swrc: %zu pores, %zu throats (%zu boundary pores, %zu hidden spheres); "
                 "network %.3f s, invasion %.3f s\n",
                 r.network.pore_count(), r.network.throat_count(), r.network.boundary_pore_count(),
                 r.network.hidden_sphere_count, r.timings.triangulation + r.timings.geometry,
                 r.timings.invasion);
    std::fprintf(stderr,
                 "swrc: air entry %.4g kPa (tangent), S_r = 0.95 at %.4g kPa, residual S_r "
                 "%.3f at %.4g kPa; van Genuchten α = 1/(%.4g kPa), n = %.3f, R² = %.4f\n",
                 a.tangent.air_entry_suction / 1e3, a.suction_at_sr_095 / 1e3,
                 a.residual_saturation, a.tangent.residual_suction / 1e3,
                 a.van_genuchten.alpha > 0 ? 1e-3 / a.van_genuchten.alpha : 0.0, a.van_genuchten.n,
                 a.van_genuchten.r_squared);
    std::fprintf(stderr, "swrc: results in %s\n", dir.string().c_str());
}

} // namespace

void resolve_packing_path(ParamSet& params, const std::filesystem::path& case_path) {
    if (case_path.empty() || !params.is_set("packing.file"))
        return;
    const std::filesystem::path p = params.text("packing.file");
    if (p.is_relative())
        params.set_text("packing.file", (case_path.parent_path() / p).lexically_normal().string(),
                        case_path.string());
}

void set_swrc_path(ParamSet& params, bool events, const std::string& suctions) {
    if (events && !suctions.empty())
        throw InputError("swrc: --events and --suctions exclude each other");
    if (!events && suctions.empty())
        return;
    const char* where = events ? "--events" : "--suctions";
    params.set_text("path.mode", events ? "events" : "steps", where);
    params.set_text("path.suctions", suctions, where);
}

void check_swrc_case(const ParamSet& params) {
    if (params.text("packing.file").empty())
        throw InputError("swrc: no packing; give --packing FILE.csv or packing.file in the case");
    (void)swrc_settings(params);
}

void run_swrc_in_folder(const ParamSet& params, const std::filesystem::path& dir, int threads,
                        bool quiet) {
    const SwrcSettings settings = swrc_settings(params);
    const io::Packing packing = io::read_packing_csv(params.text("packing.file"));
    start_run_folder(dir, params, "swrc", threads);
    if (!quiet)
        std::fprintf(stderr, "swrc: %zu spheres from %s\n", packing.size(),
                     params.text("packing.file").c_str());
    SwrcResult r;
    try {
        r = run_swrc(packing.centres, packing.radii, settings);
    } catch (const InputError& e) {
        throw InputError(params.text("packing.file") + ": " + e.what());
    }
    write_swrc_results(r, settings, params, dir, packing.centres);
    if (!quiet)
        print_figures(r, dir);
}

} // namespace dempnm::lab
