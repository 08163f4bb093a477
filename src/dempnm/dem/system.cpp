#include "dempnm/dem/system.hpp"

#include "dempnm/dem/pair_kernel.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <omp.h>
#include <string_view>

namespace dempnm::dem {
namespace {

// Local (Cundall) damping of one component: F − α|F| sign(v)  (model-brief §4.3; sign(0) = 0).
// Branchless: the sign of v is rarely predictable.
inline double damped(double f, double v, double alpha) {
    const double sign = static_cast<double>((v > 0.0) - (v < 0.0));
    return f - alpha * std::abs(f) * sign;
}

// Sums of 3-double records (x, y, z interleaved), each component summed in the order the records
// are added, so the same bits however they are computed. With AVX the three sums are lanes 1-3 of
// one 4-double vector, one add a record, each record read with the double before it into lane 0
// (inside the array for every record but the first, which is read lane by lane). Without AVX a
// 32-byte vector is emulated, far slower than three scalars (the whole step at 0.5-0.7x),
// so the sums are scalars there. Sums are passed by reference: a vector argument or result of a
// function that is not inlined would change the calling convention between builds (-Wpsabi).
#if defined(__AVX__)
using Sum3 = double __attribute__((vector_size(32), aligned(8), may_alias));
constexpr int sum_lane = 1; // the lane of x
inline void start_sum(Sum3& sum, double x, double y, double z) {
    sum = Sum3{0.0, x, y, z};
}
inline const Sum3& record_lanes(const double* base, Index k, Sum3& first_record) {
    if (k == 0) [[unlikely]] {
        first_record = Sum3{0.0, base[0], base[1], base[2]};
        return first_record;
    }
    return *reinterpret_cast<const Sum3*>(base + 3 * static_cast<std::size_t>(k) - 1);
}
inline void add_record(Sum3& sum, const double* base, Index k) {
    Sum3 first_record;
    sum += record_lanes(base, k, first_record);
}
inline void subtract_record(Sum3& sum, const double* base, Index k) {
    Sum3 first_record;
    sum -= record_lanes(base, k, first_record);
}
#else
struct Sum3 {
    double v[3];
    double operator[](int c) const { return v[c]; }
};
constexpr int sum_lane = 0;
inline void start_sum(Sum3& sum, double x, double y, double z) {
    sum = Sum3{{x, y, z}};
}
inline void add_record(Sum3& sum, const double* base, Index k) {
    const double* r = base + 3 * static_cast<std::size_t>(k);
    sum.v[0] += r[0];
    sum.v[1] += r[1];
    sum.v[2] += r[2];
}
inline void subtract_record(Sum3& sum, const double* base, Index k) {
    const double* r = base + 3 * static_cast<std::size_t>(k);
    sum.v[0] -= r[0];
    sum.v[1] -= r[1];
    sum.v[2] -= r[2];
}
#endif

} // namespace

double System::critical_timestep() const {
    const std::size_t n = particles.size();
    if (n == 0)
        return 0.0;
    // Per particle: K = Σ (kn + (1 + m r²/I) ks) over its contacts, the stiffest mode of each
    // contact (normal, and tangential with rotation). dt = safety·√2·min sqrt(m_inertial/K)
    // (model-brief §4.4; √2 from the two-body/Gershgorin bound).
    // Contacts are found from the current positions, not from the overlaps stored by the last
    // force computation: a list rebuild resets those, and step() rebuilds before it renews dt.
    std::vector<double> k(n, 0.0);
    const auto& pos = particles.position;
    const auto& rad = particles.radius;
    const LinearLaw pair_law = contact.law();
    for (std::size_t q = 0; q < pairs.size(); ++q) {
        const auto a = static_cast<std::size_t>(pairs.i[q]);
        const auto b = static_cast<std::size_t>(pairs.j[q]);
        const double rs = rad[a] + rad[b];
        if ((pos[b] - pos[a]).squaredNorm() >= rs * rs)
            continue;
        const double kk = pair_law.timestep_stiffness(pairs.normal_stiffness[q]);
        k[a] += kk;
        k[b] += kk;
    }
    const double kw = wall_contact.law().timestep_stiffness(wall_contact.normal_stiffness);
    for (const auto& w : planes)
        for (Index c : w.contacts.particle) {
            const auto p = static_cast<std::size_t>(c);
            if (rad[p] - (pos[p] - w.point).dot(w.normal) > 0.0)
                k[p] += kw;
        }
    for (const auto& cy : cylinders)
        for (Index c : cy.contacts.particle) {
            const auto p = static_cast<std::size_t>(c);
            if (std::hypot(pos[p].x() - cy.cx, pos[p].y() - cy.cy) + rad[p] - cy.radius > 0.0)
                k[p] += kw;
        }
    double best = 1e300;
    for (std::size_t p = 0; p < n; ++p) {
        double kp = k[p];
        if (kp <= 0.0) // a free particle: assume one contact with an equal sphere
            kp = pair_law.timestep_stiffness(
                contact.normal_stiffness(particles.radius[p], particles.radius[p]));
        best = std::min(best, particles.mass[p] * integrator.density_scale / kp);
    }
    return integrator.timestep_safety * std::sqrt(2.0 * best);
}

void System::forces_and_update() {
    PairKernelArgs args;
    args.position = particles.position.data()->data();
    args.velocity = particles.velocity.data()->data();
    args.angular_velocity = particles.angular_velocity.data()->data();
    args.radius = particles.radius.data();
    args.i = pairs.i.data();
    args.j = pairs.j.data();
    args.normal_stiffness = pairs.normal_stiffness.data();
    args.shear = pairs.shear.data()->data();
    args.force = pairs.force.data()->data();
    args.moment_arm = pairs.moment_arm.data()->data();
    args.overlap = pairs.overlap.data();
    args.set_law(contact.law());
    args.dt = dt;
    if (capillary.active() && pairs.capillary_base.size() == pairs.size()) {
        args.capillary_base = pairs.capillary_base.data();
        args.capillary = pairs.capillary.data();
        args.capillary_gap_fraction = capillary.gap_fraction;
    }
    // The kernel is chosen (and a bad DEMPNM_PAIR_KERNEL refused) here, not inside the region.
    active_pair_kernel();
    const std::size_t n = particles.size();
    const std::size_t np = pairs.size();
    const std::size_t groups = (np + pair_group - 1) / pair_group;
    const int team_max = omp_get_max_threads();
    acting_.clear();
    for (AttractionLaw* law : attractions_)
        if (law->active()) {
            law->begin_step(particles, pairs, rebuild_count, static_cast<std::size_t>(team_max));
            acting_.push_back(law);
        }
    // One parallel region per step. Each thread owns a contiguous run of particles (its wall
    // contacts and, after the barrier, the hooks' forces on them and their update) and a
    // contiguous run of whole pair groups. The last thread first runs the hooks' compute(). The
    // runs follow the threads' measured speed (core/balance.hpp), so the hooks' thread gets fewer
    // pairs, and they change slowly, so each core keeps its data in its own cache from step to
    // step. Nothing depends on who computes what (pair_kernel.hpp; one writer per particle), so
    // the results depend neither on the thread count nor on the split.
    std::vector<double> max_d2(static_cast<std::size_t>(team_max), 0.0);
    const bool parallel = n + np > neighbours.parallel_min_items;
    const std::size_t team = parallel ? static_cast<std::size_t>(team_max) : 1;
    pair_shares_.reset(team);
    particle_shares_.reset(team);
    using Clock = std::chrono::steady_clock;
    const bool timed = team > 1;
    auto seconds_since = [](Clock::time_point from) {
        return std::chrono::duration<double>(Clock::now() - from).count();
    };
    // Particles in runs of 8: 8 positions (or velocities) are 3 whole cache lines.
    constexpr std::size_t particle_quantum = 8;
    // Thread t's run of `count` items in a team of `size`: from the shares when the runtime gave
    // the team asked for, else equal runs (a runtime may give fewer threads, e.g. nested).
    auto run_of = [team](const ThreadShares& shares, std::size_t count, std::size_t t,
                         std::size_t size, std::size_t quantum) {
        if (size == team)
            return shares.share(count, t, quantum);
        return std::pair<std::size_t, std::size_t>(count * t / size, count * (t + 1) / size);
    };
    std::exception_ptr hook_error;
    double hook_seconds = 0.0;
    auto run_hooks = [&] {
        const Clock::time_point from = profile_phases ? Clock::now() : Clock::time_point{};
        try {
            for (ForceHook* h : hooks_)
                h->compute(particles);
        } catch (...) {
            hook_error = std::current_exception();
        }
        if (profile_phases)
            hook_seconds = seconds_since(from);
    };
    auto contacts = [&](std::size_t t, std::size_t size) {
        const Clock::time_point from = timed ? Clock::now() : Clock::time_point{};
        if (t + 1 == size && !hooks_.empty())
            run_hooks();
        const auto [p0, p1] = run_of(particle_shares_, n, t, size, particle_quantum);
        compute_wall_contacts(static_cast<Index>(p0), static_cast<Index>(p1));
        const auto [g0, g1] = run_of(pair_shares_, groups, t, size, 1);
        const std::size_t first = g0 * pair_group, last = std::min(np, g1 * pair_group);
        if (first < last) {
            linear_pair_forces(args, first, last);
            for (AttractionLaw* law : acting_)
                law->apply(particles, pairs, first, last, t);
        }
        if (timed && size == team)
            pair_shares_.record(t, seconds_since(from));
    };
    // Torques reach ext_torque_ only from frictional walls and from hooks that add them; without
    // either the update neither reads nor clears it.
    const bool torque_in_ext = !wall_contact.frictionless() ||
                               std::any_of(hooks_.begin(), hooks_.end(),
                                           [](const ForceHook* h) { return h->adds_torque(); });
    auto update = [&](std::size_t t, std::size_t size) {
        const Clock::time_point from = timed ? Clock::now() : Clock::time_point{};
        const auto [p0, p1] = run_of(particle_shares_, n, t, size, particle_quantum);
        for (const ForceHook* h : hooks_)
            h->add_particle_forces(ext_force_, ext_torque_, p0, p1);
        max_d2[t] = integrate_range(p0, p1, torque_in_ext);
        if (timed && size == team)
            particle_shares_.record(t, seconds_since(from));
    };
    Clock::time_point mark = profile_phases ? Clock::now() : Clock::time_point{};
    auto lap = [&](double& into) {
        if (!profile_phases)
            return;
        const Clock::time_point now = Clock::now();
        into += std::chrono::duration<double>(now - mark).count();
        mark = now;
    };
    const int threads = static_cast<int>(team);
#pragma omp parallel num_threads(threads) if (team > 1)
    {
        const auto size = static_cast<std::size_t>(omp_get_num_threads());
        const auto t = static_cast<std::size_t>(omp_get_thread_num());
        contacts(t, size);
#pragma omp barrier
        if (t == 0)
            lap(phase_seconds.contacts);
        if (!hook_error) // (written before the barrier by the hooks' thread)
            update(t, size);
    }
    lap(phase_seconds.integrate);
    if (hook_error)
        std::rethrow_exception(hook_error);
    if (profile_phases) { // the hooks ran inside the contacts phase, overlapped when team > 1
        phase_seconds.hooks += hook_seconds;
        if (team == 1)
            phase_seconds.contacts -= hook_seconds;
    }
    if (timed) {
        pair_shares_.rebalance();
        particle_shares_.rebalance();
    }
    for (AttractionLaw* law : acting_)
        law->end_step(pairs);
    max_displacement2_ = *std::max_element(max_d2.begin(), max_d2.end());
    wall_resultants();
}

double System::integrate_range(std::size_t p_first, std::size_t p_last, bool torque_in_ext) {
    // Per particle: sum the pair forces in a fixed order (external, fluid, pairs where it is first
    // in ascending pair order, pairs where it is second in ascending pair order), then the damped
    // leap-frog update. Plain scalars in registers: each array element is read and written once.
    // The resultants (particles.force, torque) are stored only when record_resultants_ (the last
    // step of run(n), and every step()), and the external torques read only when torque_in_ext:
    // 48 B a particle each, of about 600. Returns the largest |x − x_build|² of the range.
    const bool record = record_resultants_;
    double* pos = particles.position.data()->data();
    double* vel = particles.velocity.data()->data();
    double* omg = particles.angular_velocity.data()->data();
    double* out_f = particles.force.data()->data();
    double* out_t = particles.torque.data()->data();
    double* ext_f = ext_force_.data()->data();
    double* ext_t = ext_torque_.data()->data();
    const double* built = position_at_build.data()->data();
    const double* fluid = particles.fluid_force.size() == particles.size()
                              ? particles.fluid_force.data()->data()
                              : nullptr;
    const double* pf = pairs.force.data()->data();
    const double* pa = pairs.moment_arm.data()->data();
    const Index* first = pairs.first_begin.data();
    const Index* second = pairs.second_begin.data();
    const Index* second_k = pairs.second_pairs.data();
    const double* rad = particles.radius.data();
    const double* mass = particles.mass.data();
    const double* inertia = particles.inertia.data();
    const std::uint8_t* fixed = particles.fixed.data();
    const double alpha = integrator.local_damping;
    const double scale = integrator.density_scale;
    const double gx = integrator.gravity.x(), gy = integrator.gravity.y(),
                 gz = integrator.gravity.z();
    const double lx = integrator.damping_strain_rate.x(), ly = integrator.damping_strain_rate.y(),
                 lz = integrator.damping_strain_rate.z();
    const double ox = integrator.damping_origin.x(), oy = integrator.damping_origin.y(),
                 oz = integrator.damping_origin.z();
    const bool affine = lx != 0.0 || ly != 0.0 || lz != 0.0;
    const double h = dt;
    double max_d2 = 0.0;
    for (std::size_t p = p_first; p < p_last; ++p) {
        const std::size_t o = 3 * p;
        double fx = ext_f[o], fy = ext_f[o + 1], fz = ext_f[o + 2];
        if (fluid) {
            fx += fluid[o];
            fy += fluid[o + 1];
            fz += fluid[o + 2];
        }
        Sum3 sf, sa;
        start_sum(sf, fx, fy, fz);
        start_sum(sa, 0.0, 0.0, 0.0);
        for (Index k = first[p]; k < first[p + 1]; ++k) {
            add_record(sf, pf, k);
            add_record(sa, pa, k);
        }
        for (Index m = second[p]; m < second[p + 1]; ++m) {
            subtract_record(sf, pf, second_k[m]);
            add_record(sa, pa, second_k[m]);
        }
        fx = sf[sum_lane];
        fy = sf[sum_lane + 1];
        fz = sf[sum_lane + 2];
        const double ax = sa[sum_lane], ay = sa[sum_lane + 1], az = sa[sum_lane + 2];
        const double m = mass[p];
        fx += m * gx;
        fy += m * gy;
        fz += m * gz;
        const double r = rad[p];
        double tx = r * ax, ty = r * ay, tz = r * az;
        if (torque_in_ext) {
            tx = ext_t[o] + tx;
            ty = ext_t[o + 1] + ty;
            tz = ext_t[o + 2] + tz;
            ext_t[o] = ext_t[o + 1] = ext_t[o + 2] = 0.0;
        }
        if (record) {
            out_f[o] = fx;
            out_f[o + 1] = fy;
            out_f[o + 2] = fz;
            out_t[o] = tx;
            out_t[o + 1] = ty;
            out_t[o + 2] = tz;
        }
        ext_f[o] = ext_f[o + 1] = ext_f[o + 2] = 0.0;
        double vx = vel[o], vy = vel[o + 1], vz = vel[o + 2];
        if (!fixed[p]) {
            const double hm = h / (m * scale);
            const double hi = h / (inertia[p] * scale);
            if (affine) {
                // Damp the motion relative to the affine field only.
                vx += hm * damped(fx, vx - lx * (pos[o] - ox), alpha);
                vy += hm * damped(fy, vy - ly * (pos[o + 1] - oy), alpha);
                vz += hm * damped(fz, vz - lz * (pos[o + 2] - oz), alpha);
            } else {
                vx += hm * damped(fx, vx, alpha);
                vy += hm * damped(fy, vy, alpha);
                vz += hm * damped(fz, vz, alpha);
            }
            vel[o] = vx;
            vel[o + 1] = vy;
            vel[o + 2] = vz;
            omg[o] += hi * damped(tx, omg[o], alpha);
            omg[o + 1] += hi * damped(ty, omg[o + 1], alpha);
            omg[o + 2] += hi * damped(tz, omg[o + 2], alpha);
        }
        const double x = pos[o] + h * vx, y = pos[o + 1] + h * vy, z = pos[o + 2] + h * vz;
        pos[o] = x;
        pos[o + 1] = y;
        pos[o + 2] = z;
        const double ex = x - built[o], ey = y - built[o + 1], ez = z - built[o + 2];
        max_d2 = std::max(max_d2, ex * ex + ey * ey + ez * ez);
    }
    return max_d2;
}

void System::step() {
    if (particles.size() == 0)
        return;
    using Clock = std::chrono::steady_clock;
    const Clock::time_point start = profile_phases ? Clock::now() : Clock::time_point{};
    ensure_list();
    if (integrator.fixed_timestep > 0.0)
        dt = integrator.fixed_timestep;
    else if (dt <= 0.0 ||
             (integrator.timestep_interval > 0 && step_count % integrator.timestep_interval == 0))
        dt = critical_timestep();
    if (profile_phases)
        phase_seconds.neighbours += std::chrono::duration<double>(Clock::now() - start).count();
    forces_and_update();
    update_walls();
    ++step_count;
    time += dt;
}

void System::add_attraction(AttractionLaw* law) {
    for (AttractionLaw*& row : attractions_)
        if (std::string_view(row->name()) == law->name()) {
            row = law;
            return;
        }
    attractions_.push_back(law);
}

void System::run(std::int64_t n) {
    // Only the last step stores the resultants that measures read between runs (nothing reads
    // them inside a step). If a step throws, the flag is restored for the next call.
    struct Restore {
        bool& flag;
        ~Restore() { flag = true; }
    } restore{record_resultants_};
    for (std::int64_t s = 0; s < n; ++s) {
        record_resultants_ = s + 1 == n;
        step();
    }
}

} // namespace dempnm::dem