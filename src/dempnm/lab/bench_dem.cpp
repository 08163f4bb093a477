// `dempnm bench dem`: DEM step throughput (lab/bench.hpp).
#include "dempnm/core/error.hpp"
#include "dempnm/core/rng.hpp"
#include "dempnm/core/timer.hpp"
#include "dempnm/coupling/capillary.hpp"
#include "dempnm/coupling/coupling_parameters.hpp"
#include "dempnm/dem/dem_parameters.hpp"
#include "dempnm/dem/measure.hpp"
#include "dempnm/dem/pair_kernel.hpp"
#include "dempnm/io/dem_output.hpp"
#include "dempnm/io/json.hpp"
#include "dempnm/io/packing_csv.hpp"
#include "dempnm/lab/bench.hpp"
#include "dempnm/lab/prepare_run.hpp"
#include "dempnm/lab/run_folder.hpp"
#include "dempnm/lab/specimen.hpp"
#include "dempnm/lab/specimen_test.hpp"
#include "dempnm/lab/wetting.hpp"

#include <cstdio>
#include <memory>

namespace dempnm::lab {
namespace {

/// A compressed box packing with the paper's grading: densest state at 80 kPa (friction 0 during
/// compression), then friction 0.5 restored: 5–6 contacts per particle.
io::Packing generate_packing(std::int64_t n, std::int64_t seed) {
    ParamSet params(prepare_schema());
    params.set_integer("specimen.particles", n, "--generate");
    params.set_integer("specimen.seed", seed, "--seed");
    params.set_text("specimen.mould", "box", "bench");
    params.set_number("specimen.aspect_ratio", 1.0, "bench");
    params.set_number("compression.target_void_ratio", 0.0, "bench");
    params.set_number("compression.final_unbalanced_force_ratio", 1e-2, "bench");
    SpecimenParams sp = specimen_params(params);
    dem::System s;
    dem::apply_dem_parameters(params, s);
    std::fprintf(stderr, "bench dem: generating a compressed packing of %lld spheres...\n",
                 static_cast<long long>(n));
    const auto rep = prepare_specimen(sp, s, dem::particle_density(params), {});
    std::fprintf(stderr, "bench dem: generated e = %.3f, Z = %.2f in %.0f s\n",
                 rep.final.void_ratio, rep.final.coordination, rep.seconds);
    return io::packing_of(s);
}

/// The packing's spheres in a box of walls: --box or the packing's bounding box, moved in by
/// --squeeze. Returns the box.
pnm::Specimen load_box(const BenchDemOptions& o, const ParamSet& params, const io::Packing& packing,
                       dem::System& s) {
    dem::apply_dem_parameters(params, s);
    const double density = dem::particle_density(params);
    Vec3 lo = packing.centres[0], hi = packing.centres[0];
    for (std::size_t k = 0; k < packing.size(); ++k) {
        s.particles.add(packing.centres[k], packing.radii[k], density,
                        static_cast<std::int64_t>(k));
        lo = lo.cwiseMin(packing.centres[k] - Vec3::Constant(packing.radii[k]));
        hi = hi.cwiseMax(packing.centres[k] + Vec3::Constant(packing.radii[k]));
    }
    if (!o.box.empty()) {
        const auto b = parse_number_list(o.box, "", "--box");
        if (b.size() != 6)
            throw InputError("--box: found " + std::to_string(b.size()) + " values in '" + o.box +
                             "', expected 6 (xmin,ymin,zmin,xmax,ymax,zmax)");
        lo = Vec3(b[0], b[1], b[2]);
        hi = Vec3(b[3], b[4], b[5]);
    }
    // --squeeze: the walls moved in by that fraction of the box size (half on each side), so that
    // the packing is held compressed (5–6 contacts per particle) instead of being released.
    const Vec3 inset = 0.5 * o.squeeze * (hi - lo);
    lo += inset;
    hi -= inset;
    for (int d = 0; d < 3; ++d) {
        dem::PlaneWall a, b;
        a.point = lo;
        a.normal = Vec3::Unit(d);
        b.point = hi;
        b.normal = -Vec3::Unit(d);
        s.planes.push_back(a);
        s.planes.push_back(b);
    }
    pnm::Specimen box;
    box.shape = pnm::SpecimenShape::box;
    box.box_min = lo;
    box.box_max = hi;
    return box;
}

/// --capillary: the capillary attraction on, with β drawn at random or from the packing's
/// drained pore network (the box's bottom and top walls as water and air reservoirs). Returns the
/// coupling of --beta network (else null); `network_seconds` is its network's build time.
std::unique_ptr<coupling::CapillaryCoupling> set_capillary(const BenchDemOptions& o,
                                                           const pnm::Specimen& box, dem::System& s,
                                                           double& network_seconds) {
    network_seconds = 0.0;
    if (!(o.capillary > 0.0))
        return nullptr;
    s.capillary.rule = coupling::parse_beta_rule(o.beta_rule, "--beta-rule");
    if (o.beta != "network") {
        Rng rng(static_cast<std::uint64_t>(o.seed));
        for (double& b : s.particles.beta)
            b = rng.uniform(0.0, 1.0);
        s.capillary.suction = o.capillary;
        s.refresh_capillary();
        return nullptr;
    }
    coupling::CouplingOptions co;
    co.suction = o.capillary;
    co.rule = s.capillary.rule;
    co.model = coupling::parse_water_model(o.model, "--model");
    co.pendular_bridges = coupling::pendular_bridges_by_default(co.model); // as "auto"
    auto water = std::make_unique<coupling::CapillaryCoupling>(co);
    water->update(s, box, 0.0);
    network_seconds = water->figures().last_build_seconds;
    std::fprintf(stderr, "bench dem: network at s = %g Pa: S_r = %.3f, mean beta %.3f, %.2f s\n",
                 o.capillary, water->figures().degree_of_saturation, water->figures().mean_beta,
                 network_seconds);
    return water;
}

/// The timed steps. pore_pressure: the fluid forces are recomputed every refresh_interval steps
/// (as the wetting does after each chunk), inside the timed run; their share is timed apart too
/// (`refresh_seconds`). Returns the seconds of the whole.
double timed_run(const BenchDemOptions& o, const pnm::Specimen& box, dem::System& s,
                 coupling::CapillaryCoupling* water, double& refresh_seconds) {
    const bool refresh = water && water->options().model == coupling::WaterModel::pore_pressure;
    refresh_seconds = 0.0;
    Timer timer;
    if (!refresh) {
        s.run(o.steps);
        return timer.seconds();
    }
    for (std::int64_t done = 0; done < o.steps;) {
        const std::int64_t n = std::min<std::int64_t>(o.refresh_interval, o.steps - done);
        s.run(n);
        done += n;
        Timer r;
        water->refresh_fluid(s, box);
        refresh_seconds += r.seconds();
    }
    return timer.seconds();
}

} // namespace

std::string bench_dem(const BenchDemOptions& o, const ParamSet& params) {
    const int threads = use_threads(o.threads);
    if (!o.kernel.empty())
        dem::select_pair_kernel(dem::parse_pair_kernel(o.kernel, "--kernel"));
    dem::System s;
    pnm::Specimen box;
    if (!o.specimen.empty()) {
        s = read_prepared_specimen(o.specimen);
        if (o.capillary > 0.0 && o.beta == "network") // the network's outline: the mould
            box = mould_outline(s);
    } else {
        const io::Packing packing = o.packing.empty() ? generate_packing(o.generate, o.seed)
                                                      : io::read_packing_csv(o.packing);
        if (!o.write_packing.empty())
            io::write_packing_csv(o.write_packing, packing);
        box = load_box(o, params, packing, s);
    }
    double network_seconds = 0.0, refresh_seconds = 0.0;
    const auto water = set_capillary(o, box, s, network_seconds);
    // Warm-up: the first Verlet build, the timestep and the first steps are not timed.
    s.run(o.warmup);
    const auto cc0 = dem::count_contacts(s);
    const std::int64_t rebuilds0 = s.rebuild_count;
    s.profile_phases = o.phases;
    const double seconds = timed_run(o, box, s, water.get(), refresh_seconds);
    const auto cc = dem::count_contacts(s);
    const double n = static_cast<double>(s.particles.size());
    io::JsonObject j;
    j.add("benchmark", "dem")
        .add("particles", s.particles.size())
        .add("steps", o.steps)
        .add("threads", threads)
        .add("pair_kernel", dem::pair_kernel_name(dem::active_pair_kernel()))
        .add("contacts_per_particle", cc.coordination)
        .add("contacts_per_particle_start", cc0.coordination)
        .add("verlet_pairs_per_particle", static_cast<double>(s.pairs.size()) / n)
        .add("rebuilds", s.rebuild_count - rebuilds0)
        .add("squeeze", o.squeeze)
        .add("specimen", o.specimen)
        .add("warmup_steps", o.warmup)
        .add("capillary_suction_Pa", o.capillary)
        .add("capillary_pairs_per_particle", static_cast<double>(cc.capillary_pairs) / n)
        .add("network_seconds", network_seconds)
        .add("model", o.model)
        .add("fluid_refresh_seconds", refresh_seconds)
        .add("pendular_bridges",
             water && water->bridges() ? water->bridges()->figures().bridges : std::size_t{0})
        .add("timestep_s", s.dt)
        .add("seconds", seconds)
        .add("particle_steps_per_second", n * static_cast<double>(o.steps) / seconds);
    if (o.phases) {
        const auto& ph = s.phase_seconds;
        j.add("seconds_neighbours", ph.neighbours)
            .add("seconds_contacts", ph.contacts)
            .add("seconds_integrate", ph.integrate);
    }
    return j.line();
}

} // namespace dempnm::lab
