// The triaxial test (lab/triaxial.hpp) as a script on the experiment layer (lab/experiment.hpp):
// begin() is the consolidation (membrane seating, isotropic unloading to sigma_3, wetting), the
// one stage after it the shear; the state beside the System goes through core/archive.
#include "dempnm/lab/triaxial.hpp"

#include "dempnm/core/archive.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/core/progress.hpp"
#include "dempnm/core/timer.hpp"
#include "dempnm/dem/measure.hpp"
#include "dempnm/io/archive.hpp"
#include "dempnm/io/atomic_file.hpp"
#include "dempnm/io/checkpoint.hpp"
#include "dempnm/lab/specimen_test.hpp"
#include "dempnm/lab/stages.hpp"
#include "dempnm/lab/triaxial_experiment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace dempnm::lab {

template <class A> void fields(A& a, TriaxialRow& r) {
    a("step", r.step);
    a("axial_strain", r.axial_strain);
    a("volumetric_strain", r.volumetric_strain);
    a("void_ratio", r.void_ratio);
    a("deviator_stress", r.deviator_stress);
    a("mean_stress", r.mean_stress);
    a("axial_stress", r.axial_stress);
    a("radial_stress", r.radial_stress);
    a("contact_axial_stress", r.contact_axial_stress);
    a("contact_radial_stress", r.contact_radial_stress);
    a("capillary_axial_stress", r.capillary_axial_stress);
    a("capillary_radial_stress", r.capillary_radial_stress);
    a("degree_of_saturation", r.degree_of_saturation);
    a("coordination", r.coordination);
    a("mechanical_coordination", r.mechanical_coordination);
    a("fabric_anisotropy", r.fabric_anisotropy);
    a("inertial_number", r.inertial_number);
}
static_assert(sizeof(TriaxialRow) == 17 * 8, "TriaxialRow changed: update its fields()");

namespace detail {
namespace {

constexpr std::uint32_t state_version = 3; ///< 3 added dry_from and dry_seconds
constexpr std::size_t row_bytes = 17 * 8;

/// The shear state's fields (triaxial.state version 3; a version-2 state, of an earlier run, has
/// no shared dry consolidation) and the step it belongs to.
template <class A> void fields(A& a, ShearState& s, std::int64_t& step) {
    std::uint32_t version = state_version;
    a("version", version);
    if constexpr (A::reading)
        if (version < 2 || version > state_version)
            a.fail("version " + std::to_string(version) + ", expected 2 to " +
                   std::to_string(state_version));
    a("step", step);
    for (double* v : {&s.h0,
                      &s.v0,
                      &s.solid_volume,
                      &s.strain_rate,
                      &s.d50,
                      &s.density,
                      &s.next_output,
                      &s.next_checkpoint,
                      &s.next_snapshot,
                      &s.consolidation_seconds,
                      &s.consolidation_lw_radial,
                      &s.equilibrium_reached,
                      &s.consolidation_ufr,
                      &s.seating_stress,
                      &s.seating_steps,
                      &s.seating_reached,
                      &s.seating_void_ratio,
                      &s.consolidation_mean_beta,
                      &s.radial_rate,
                      &s.last_cross_section})
        a("shear state", *v);
    a("shear_start_step", s.shear_start_step);
    a("consolidation_steps", s.consolidation_steps);
    lab::fields(a, s.consolidation);
    a.list("rows", s.rows, row_bytes, [&](TriaxialRow& r) { lab::fields(a, r); });
    a("membrane state", s.membrane);
    a("water state", s.water);
    if (version >= 3) {
        a("dry consolidation from", s.dry_from);
        a("dry consolidation seconds", s.dry_seconds);
    }
}

double fabric_anisotropy(const dem::System& s) {
    Mat3 phi = Mat3::Zero();
    std::size_t n = 0;
    for (std::size_t k = 0; k < s.pairs.size(); ++k) {
        if (!s.pairs.in_contact(k))
            continue;
        const Vec3 d = (s.particles.position[static_cast<std::size_t>(s.pairs.j[k])] -
                        s.particles.position[static_cast<std::size_t>(s.pairs.i[k])])
                           .normalized();
        phi += d * d.transpose();
        ++n;
    }
    if (n == 0)
        return 0.0;
    phi /= static_cast<double>(n);
    const Mat3 dev = phi - Mat3::Identity() * (phi.trace() / 3.0);
    const double a = 7.5 * std::sqrt(1.5 * (dev.array() * dev.array()).sum());
    return dev(2, 2) >= 0.0 ? a : -a;
}

} // namespace

Triaxial::Triaxial(const TriaxialParams& p, const TriaxialRun& run, WaterCoupling* water)
    : Experiment(run), p_(p), water_(water), membrane_(p.membrane),
      membrane_series_(run.out_dir / "membrane.pvd") {
    if (p_.preset == "paper") {
        dem::System specimen;
        io::load_checkpoint(run_.specimen_dir / "specimen.checkpoint", specimen);
        paper_differences_ = paper_specimen_differences(specimen);
    }
    s_.profile_phases = true; // the phase split (membrane = hooks) goes to summary.json
}

void Triaxial::begin() {
    // triaxial.stiffness_scale: every contact stiffness (particle E, wall kn) and the stored
    // shear springs (the same elastic displacement) times the factor; the consolidation then
    // brings the specimen to rest at its new, larger overlaps. (A resume loads the scaled System.)
    scale_contact_stiffness(s_, p_.stiffness_scale);
    consolidate();
}

std::vector<Stage> Triaxial::stages() {
    return {{"shear", [] { return true; }, [this] { shear(); }}};
}

std::string Triaxial::save_state() {
    if (membrane())
        st_.membrane = membrane_.save_state();
    if (water_)
        st_.water = water_->save_state();
    std::int64_t step = s_.step_count;
    ArchiveWriter w;
    fields(w, st_, step);
    return w.take();
}

void Triaxial::restore(const std::string& state) {
    ArchiveReader r(state, (run_.out_dir / state_file()).string());
    std::int64_t step = 0;
    fields(r, st_, step);
    r.expect_end();
    if (step != s_.step_count)
        throw InputError((run_.out_dir / state_file()).string() + " belongs to step " +
                         std::to_string(step) + " but " + name() + ".checkpoint to step " +
                         std::to_string(s_.step_count) + "; remove both to restart the test");
    membrane_series_.resume_before(st_.next_snapshot - Cadence::tolerance);
    if (membrane()) {
        membrane_.load_state(st_.membrane);
        membrane_.reattach(s_, SpecimenBoundary::bottom, SpecimenBoundary::top);
    }
    if (water_)
        water_->load_state(st_.water, s_);
    bind();
    boundary_.update_areas(s_);
    start_shear();
}

void Triaxial::bind() {
    boundary_ = membrane() ? SpecimenBoundary::flexible(membrane_) : SpecimenBoundary::rigid(s_);
}

/// The membrane transmits the pore water's pull on it to the particles (pore pressure).
void Triaxial::pass_fluid_tension() {
    if (membrane() && water_) {
        membrane_.set_fluid_tension(water_->lateral_fluid_tension());
        membrane_.balance_fluid_resultant();
    }
}

TriaxialRow Triaxial::measure() {
    boundary_.update_areas(s_);
    TriaxialRow r;
    r.step = s_.step_count;
    const double v = boundary_.volume(s_);
    r.axial_strain = st_.h0 > 0 ? axial_strain() : 0.0;
    r.volumetric_strain = st_.v0 > 0 ? (st_.v0 - v) / st_.v0 : 0.0;
    r.void_ratio = v / st_.solid_volume - 1.0;
    r.axial_stress = 0.5 * (s_.planes[0].stress() + s_.planes[1].stress());
    r.radial_stress = boundary_.lateral_stress(s_);
    r.deviator_stress = r.axial_stress - r.radial_stress;
    r.mean_stress = (r.axial_stress + 2.0 * r.radial_stress) / 3.0;
    const Mat3 moment = membrane() ? membrane_.love_weber_moment() : Mat3::Zero();
    const StressSplit split = split_stress(s_, v, water_, membrane() ? &moment : nullptr);
    r.capillary_axial_stress = split.water_axial;
    r.capillary_radial_stress = split.water_radial;
    r.degree_of_saturation = split.degree_of_saturation;
    r.contact_axial_stress = split.contact_axial;
    r.contact_radial_stress = split.contact_radial;
    const auto cc = dem::count_contacts(s_);
    r.coordination = cc.coordination;
    r.mechanical_coordination = cc.mechanical_coordination;
    r.fabric_anisotropy = fabric_anisotropy(s_);
    const double p = std::max(r.mean_stress, 1e-30);
    r.inertial_number =
        st_.strain_rate * st_.d50 * std::sqrt(st_.density * s_.integrator.density_scale / p);
    return r;
}

void Triaxial::consolidate() {
    Timer t;
    const std::int64_t start = s_.step_count;
    const dem::ParticleStore& ps = s_.particles;
    st_.solid_volume = 0.0;
    for (double r : ps.radius)
        st_.solid_volume += 4.0 / 3.0 * pi * r * r * r;
    st_.d50 = d50_of(ps);
    st_.density = ps.mass[0] / (4.0 / 3.0 * pi * std::pow(ps.radius[0], 3));
    s_.integrator.gravity = Vec3::Zero();
    // The membrane replaces the mould at the stress the specimen was prepared at (its
    // platens' servo target in the checkpoint), like a specimen consolidated in the cell:
    // the layer that rested against the rigid wall rearranges under the flexible boundary
    // (a surface particle is pushed into the pocket between its neighbours). Under the
    // higher stress this takes about a third of the steps it takes at a low sigma_3 (measured
    // on 2,000 spheres: UFR 0.008 after 42,000 steps at 80 kPa, 0.013 after 130,000 at
    // 10 kPa, the same void ratio either way); the unloading to sigma_3 is then elastic.
    const auto& prepared = s_.planes[SpecimenBoundary::top];
    const double seating = prepared.control == dem::WallControl::servo
                               ? std::max(prepared.servo.target_stress, 0.0)
                               : 0.0;
    EquilibriumTarget target;
    target.axial_stress = target.lateral_stress = p_.confining_stress;
    target.stress_tolerance = p_.stress_tolerance * p_.confining_stress;
    target.unbalanced_force_ratio = p_.unbalanced_force_ratio;
    target.max_strain_rate = p_.max_servo_strain_rate;
    target.max_stage_steps = p_.consolidation_max_steps;
    Progress progress("consolidation", run_.quiet);
    const auto observe = [&](const dem::System& s, const EquilibriumReport& r) {
        progress.update(std::min(1.0, 1e-3 / std::max(r.unbalanced_force_ratio, 1e-3)),
                        "sa=" + std::to_string(r.axial_stress / 1e3) +
                            " sr=" + std::to_string(r.lateral_stress / 1e3) +
                            " kPa e=" + std::to_string(r.volume / st_.solid_volume - 1.0) +
                            " ufr=" + std::to_string(r.unbalanced_force_ratio) + " step " +
                            std::to_string(s.step_count));
    };
    // The dry part is the same in every test of one specimen and case: a shared folder holds it
    // once (SpecimenTestRun::shared_consolidation), and loading it continues bit for bit as the
    // test that ran it went on (io/checkpoint.hpp).
    EquilibriumReport eq;
    if (!read_shared_dry(eq)) {
        eq = dry_consolidation(target, seating, observe);
        st_.dry_from.clear();
        st_.dry_seconds = t.seconds();
        write_shared_dry(eq);
    }
    if (water_) {
        water_->attach(s_);
        pass_fluid_tension();
        // The network follows the wetting's rearrangement (update policy, fluid refresh),
        // as in `dempnm wet`, and the membrane the water's pull of the current network.
        const auto follow_water = [&](dem::System& s) {
            water_->after_chunk(s, 0.0);
            pass_fluid_tension();
        };
        eq = servo_to_equilibrium(s_, boundary_, target, p_.chunk, p_.max_steps, "wetting", observe,
                                  follow_water);
    }
    st_.equilibrium_reached = eq.reached ? 1.0 : 0.0;
    st_.consolidation_ufr = eq.unbalanced_force_ratio;
    progress.finish((eq.reached ? "equilibrium at step "
                                : "NOT in equilibrium (step cap reached; unbalanced-force "
                                  "ratio " +
                                      std::to_string(eq.unbalanced_force_ratio) + ") at step ") +
                    std::to_string(s_.step_count));
    st_.h0 = boundary_.height(s_);
    st_.v0 = boundary_.volume(s_);
    st_.strain_rate =
        p_.strain_rate > 0.0
            ? p_.strain_rate
            : p_.inertial_number / (st_.d50 * std::sqrt(st_.density * s_.integrator.density_scale /
                                                        p_.confining_stress));
    st_.consolidation = measure();
    st_.consolidation_mean_beta = water_ ? water_->mean_beta() : 0.0;
    st_.consolidation_steps = s_.step_count - start;
    st_.consolidation_seconds = t.seconds();
    st_.shear_start_step = s_.step_count;
    st_.next_output = 0.0;
    st_.next_checkpoint = p_.checkpoint_strain_interval;
    st_.next_snapshot = 0.0;
    st_.rows.clear();
    st_.radial_rate = 0.5 * st_.strain_rate; // isochoric start: ε̇_r = ε̇_a / 2
    st_.last_cross_section = boundary_.cross_section(s_);
    start_shear();
}

/// The membrane's seating at the preparation stress `seating` (when above sigma_3) and the
/// isotropic unloading to sigma_3: everything of the consolidation before the water attaches.
EquilibriumReport Triaxial::dry_consolidation(const EquilibriumTarget& target, double seating,
                                              const EquilibriumObserver& observe) {
    const bool seat = membrane() && seating > (1.0 + p_.stress_tolerance) * p_.confining_stress;
    if (membrane()) {
        membrane_.set_pressure(seat ? seating : p_.confining_stress);
        membrane_.attach(s_, SpecimenBoundary::bottom, SpecimenBoundary::top);
    }
    bind();
    st_.seating_stress = seat ? seating : 0.0;
    if (seat) {
        EquilibriumTarget at_seating = target;
        at_seating.axial_stress = at_seating.lateral_stress = seating;
        at_seating.stress_tolerance = p_.stress_tolerance * seating;
        const EquilibriumReport r =
            servo_to_equilibrium(s_, boundary_, at_seating, p_.chunk, p_.max_steps,
                                 "membrane seating at the preparation stress", observe);
        st_.seating_steps = static_cast<double>(r.steps);
        st_.seating_reached = r.reached ? 1.0 : 0.0;
        st_.seating_void_ratio = r.volume / st_.solid_volume - 1.0;
        membrane_.set_pressure(p_.confining_stress);
    }
    return servo_to_equilibrium(s_, boundary_, target, p_.chunk, p_.max_steps,
                                "isotropic unloading to sigma_3", observe);
}

namespace {

constexpr std::uint32_t shared_dry_version = 1;

std::filesystem::path shared_dry_file(const SpecimenTestRun& run) {
    return run.shared_consolidation / "dry_consolidation.checkpoint";
}

/// The shared dry consolidation's state beside its System: the key it was made for, the seating
/// and the unloading's report, its wall time and the membrane.
template <class A>
void shared_dry_fields(A& a, std::string& key, ShearState& st, EquilibriumReport& eq,
                       std::string& membrane) {
    std::uint32_t version = shared_dry_version;
    a("version", version);
    if constexpr (A::reading)
        if (version != shared_dry_version)
            a.fail("version " + std::to_string(version) + ", expected " +
                   std::to_string(shared_dry_version));
    a("key", key);
    double reached = eq.reached ? 1.0 : 0.0;
    for (double* v : {&st.seating_stress, &st.seating_steps, &st.seating_reached,
                      &st.seating_void_ratio, &st.dry_seconds, &eq.axial_stress, &eq.lateral_stress,
                      &eq.unbalanced_force_ratio, &eq.volume, &eq.bottom_axial_stress, &reached})
        a("dry consolidation", *v);
    eq.reached = reached > 0.5;
    a("steps", eq.steps);
    a("membrane state", membrane);
}

/// The first line where `a` and `b` differ, each side named, for the mismatch message.
std::string first_difference(const std::string& here, const std::string& there) {
    std::istringstream a(here), b(there);
    std::string x, y;
    while (true) {
        const bool more_a = static_cast<bool>(std::getline(a, x));
        const bool more_b = static_cast<bool>(std::getline(b, y));
        if (!more_a && !more_b)
            return "none";
        if (!more_a || !more_b || x != y)
            return "'" + (more_a ? x : std::string("(nothing)")) + "' here, '" +
                   (more_b ? y : std::string("(nothing)")) + "' there";
    }
}

/// InputError unless the shared dry consolidation `file` was made for `key`.
void require_key(const std::filesystem::path& file, const std::string& key,
                 const std::string& stored) {
    if (stored != key)
        throw InputError(file.string() +
                         ": a dry consolidation of another specimen or other parameters (first "
                         "difference: " +
                         first_difference(key, stored) +
                         "); remove it, or give this test another --shared-consolidation folder");
}

/// Load the shared dry consolidation `file` into `s`, `st` (the seating's figures, the dry part's
/// wall time) and `eq`; returns its membrane state. InputError unless it was made for `key`.
std::string load_shared_dry(const std::filesystem::path& file, const std::string& key,
                            dem::System& s, ShearState& st, EquilibriumReport& eq) {
    std::string extra, stored, membrane;
    io::load_checkpoint(file, s, &extra);
    ArchiveReader r(extra, file.string());
    shared_dry_fields(r, stored, st, eq, membrane);
    r.expect_end();
    require_key(file, key, stored);
    return membrane;
}

} // namespace

void check_shared_dry(const SpecimenTestRun& run) {
    const auto file = shared_dry_file(run);
    if (run.shared_consolidation.empty() || !std::filesystem::exists(file))
        return;
    dem::System s;
    ShearState st;
    EquilibriumReport eq;
    (void)load_shared_dry(file, run.dry_key, s, st, eq);
}

bool Triaxial::read_shared_dry(EquilibriumReport& eq) {
    const auto file = shared_dry_file(run_);
    if (run_.shared_consolidation.empty() || !std::filesystem::exists(file))
        return false;
    // Into the test's own System, as a resume loads its checkpoint (the hooks are added below).
    const std::string membrane_state = load_shared_dry(file, run_.dry_key, s_, st_, eq);
    st_.dry_from = file.string();
    // As restore() does, before the water (which attaches after the dry part).
    if (membrane()) {
        membrane_.load_state(membrane_state);
        membrane_.reattach(s_, SpecimenBoundary::bottom, SpecimenBoundary::top);
    }
    bind();
    boundary_.update_areas(s_);
    if (!run_.quiet)
        std::fprintf(stderr,
                     "consolidation: the membrane's seating and the unloading to sigma_3 "
                     "read from %s (step %lld)\n",
                     file.c_str(), static_cast<long long>(s_.step_count));
    return true;
}

void Triaxial::write_shared_dry(const EquilibriumReport& eq) const {
    if (run_.shared_consolidation.empty())
        return;
    std::string key = run_.dry_key, membrane_state = membrane() ? membrane_.save_state() : "";
    ShearState st = st_;
    EquilibriumReport report = eq;
    ArchiveWriter w;
    shared_dry_fields(w, key, st, report, membrane_state);
    io::ensure_directory(run_.shared_consolidation);
    io::save_checkpoint(shared_dry_file(run_), s_, w.take());
}

void Triaxial::start_shear() {
    // The lateral servo must follow the shear's radial expansion (about ε̇/2, more when
    // dilating): its speed cap is at least 20 ε̇ × the radius.
    // The membrane keeps the pressure the consolidation chose for sigma_3 (the target over
    // the share it exerts: SpecimenBoundary::servo), saved in its state: setting it again
    // here would give a resumed run another value than the run that went straight on.
    if (!membrane())
        boundary_.servo(s_, p_.confining_stress, p_.confining_stress,
                        std::max(p_.max_servo_strain_rate, 20.0 * st_.strain_rate));
    auto& top = s_.planes[SpecimenBoundary::top];
    top.control = dem::WallControl::velocity;
    top.velocity = Vec3(0, 0, -st_.strain_rate * st_.h0);
    auto& bottom = s_.planes[SpecimenBoundary::bottom];
    bottom.control = dem::WallControl::velocity;
    bottom.velocity = Vec3::Zero();
}

/// The affine field of the shear: v_z = v_top (z − z_bottom) / H (bottom fixed), v_r = ε̇_r r
/// about the specimen axis, ε̇_r from the rate of change of the cross-section V/H over the
/// past chunks (follow_radial_rate).
void Triaxial::set_damping_reference() {
    auto& in = s_.integrator;
    if (boundary_.lateral() == LateralBoundary::walls) {
        // Box: the side walls follow the lateral rate (feed-forward: outward is against
        // their inward normals) whatever the damping reference; their servo corrects the
        // stress. Without it they lag a dilating specimen (measured at I = 1e-2 on 300
        // spheres: sigma_r 18-21 kPa for a 10 kPa target; with it 9.8-10.3 kPa).
        auto& w = s_.planes;
        const double wx = w[3].point.x() - w[2].point.x();
        const double wy = w[5].point.y() - w[4].point.y();
        w[2].servo_feed_velocity = w[3].servo_feed_velocity = -st_.radial_rate * 0.5 * wx;
        w[4].servo_feed_velocity = w[5].servo_feed_velocity = -st_.radial_rate * 0.5 * wy;
    }
    if (p_.damping_reference != "affine") {
        in.damping_strain_rate = in.damping_origin = Vec3::Zero();
        if (boundary_.lateral() == LateralBoundary::mould)
            s_.cylinders.at(0).servo_feed_velocity = 0.0;
        return;
    }
    const auto& top = s_.planes[SpecimenBoundary::top];
    const auto& bottom = s_.planes[SpecimenBoundary::bottom];
    const double h = boundary_.height(s_);
    const double axial = h > 0.0 ? top.velocity.z() / h : 0.0;
    in.damping_strain_rate = Vec3(st_.radial_rate, st_.radial_rate, axial);
    if (boundary_.lateral() == LateralBoundary::walls) { // box: about its centre line
        const auto& w = s_.planes;
        in.damping_origin = Vec3(0.5 * (w[2].point.x() + w[3].point.x()),
                                 0.5 * (w[4].point.y() + w[5].point.y()), bottom.point.z());
        return;
    }
    auto& axis = s_.cylinders.at(0);
    in.damping_origin = Vec3(axis.cx, axis.cy, bottom.point.z());
    // The rigid servo cylinder follows the same radial rate (feed-forward), its servo
    // corrects the stress.
    if (!membrane())
        axis.servo_feed_velocity = st_.radial_rate * axis.radius;
}

/// ε̇_r = ½ d ln(V/H)/dt, smoothed over about ten chunks (deterministic, in the state).
void Triaxial::follow_radial_rate(std::int64_t steps) {
    const double a = boundary_.cross_section(s_);
    if (st_.last_cross_section > 0.0 && a > 0.0 && steps > 0) {
        const double rate =
            0.5 * std::log(a / st_.last_cross_section) / (static_cast<double>(steps) * s_.dt);
        st_.radial_rate = 0.9 * st_.radial_rate + 0.1 * rate;
    }
    st_.last_cross_section = a;
}

void Triaxial::write_csv() const {
    std::string text = triaxial_csv_header();
    for (const auto& r : st_.rows)
        text += triaxial_csv_row(r);
    io::write_text_file(run_.out_dir / "triaxial.csv", text);
}

void Triaxial::shear() {
    const double target = p_.axial_strain_target;
    if (p_.shear_local_damping >= 0.0) // (also on a resume: the same value, nothing changes)
        s_.integrator.local_damping = p_.shear_local_damping;
    Progress progress("shear", run_.quiet);
    const double eps = Cadence::tolerance;
    const double snapshot_interval =
        p_.snapshot_strain_interval > 0 ? p_.snapshot_strain_interval : 2.0;
    Cadence outputs{st_.next_output, p_.output_strain_interval};
    Cadence snapshots{st_.next_snapshot, snapshot_interval};
    Cadence checkpoints{st_.next_checkpoint, p_.checkpoint_strain_interval};
    if (st_.rows.empty()) {
        st_.rows.push_back(measure());
        st_.next_output = p_.output_strain_interval;
        write_csv();
        snapshot(0.0);
        st_.next_snapshot = snapshot_interval;
    }
    bool finished = axial_strain() >= target - eps;
    while (!finished) {
        // The last chunk is shortened so that the test ends at the target strain.
        const double per_step = st_.strain_rate * s_.dt / std::max(1.0 - axial_strain(), 1e-9);
        std::int64_t n = p_.chunk;
        if (per_step > 0.0) {
            const double left = (target - axial_strain()) / per_step;
            if (left < static_cast<double>(n))
                n = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(left)));
        }
        set_damping_reference();
        s_.run(n);
        boundary_.after_chunk(s_);
        follow_radial_rate(n);
        const double ea = axial_strain();
        if (water_) {
            water_->after_chunk(s_, ea);
            pass_fluid_tension();
        }
        finished = ea >= target - eps;
        if (outputs.due(ea) || finished) {
            st_.rows.push_back(measure());
            outputs.pass(ea);
            write_csv();
            const auto& r = st_.rows.back();
            progress.update(ea / target, "ea=" + std::to_string(ea) +
                                             " q=" + std::to_string(r.deviator_stress / 1e3) +
                                             " kPa ev=" + std::to_string(r.volumetric_strain) +
                                             " step " + std::to_string(s_.step_count));
        }
        if (snapshots.due(ea) || finished) {
            snapshot(ea);
            snapshots.pass(ea);
        }
        checkpoint_when(checkpoints, ea, finished);
        check_step_budget(s_, p_.max_steps, "shear",
                          "axial strain " + std::to_string(ea) + " of " + std::to_string(target));
        stop_point(finished, "triaxial, shear at axial strain " + std::to_string(ea));
    }
    progress.finish("axial strain " + std::to_string(axial_strain()));
}

} // namespace detail

std::string dry_consolidation_key(const ParamSet& params,
                                  const std::filesystem::path& specimen_dir) {
    const std::string bytes =
        io::read_file_bytes(specimen_dir / "specimen.checkpoint", "specimen checkpoint");
    char head[96];
    std::snprintf(head, sizeof head, "specimen.checkpoint = %zu bytes, FNV-1a 64 %016llx\n",
                  bytes.size(), static_cast<unsigned long long>(io::fnv1a64(bytes)));
    std::string lines = head;
    for (const ParamSpec& spec : params.schema())
        if (spec.key.rfind("coupling.", 0) != 0)
            lines += spec.key + " = " + params.value_toml(spec.key) + "\n";
    return lines;
}

void check_triaxial(const TriaxialParams& p, const TriaxialRun& run) {
    const dem::System s = read_prepared_specimen(run.specimen_dir);
    const SpecimenBoundary b = SpecimenBoundary::rigid(s);
    const bool box = p.lateral_boundary == "box";
    if (b.lateral() != LateralBoundary::mould && !box)
        throw InputError("--specimen " + run.specimen_dir.string() +
                         ": a box specimen; triaxial.lateral_boundary = \"" + p.lateral_boundary +
                         "\" needs a cylindrical one (specimen.mould = \"cylinder\"), or use "
                         "triaxial.lateral_boundary = \"box\"");
    if (b.lateral() != LateralBoundary::walls && box)
        throw InputError("--specimen " + run.specimen_dir.string() +
                         ": a cylindrical specimen; triaxial.lateral_boundary = \"box\" needs one "
                         "prepared in a box (specimen.mould = \"box\")");
    if (box && run.has_suction)
        throw InputError("triaxial.lateral_boundary = \"box\" with --suction: the box test is dry "
                         "only (the water coupling needs a cylindrical specimen)");
    // A shared dry consolidation of another specimen or case is refused before any work.
    detail::check_shared_dry(run);
    // The sheared specimen must stay at least 5 largest diameters high.
    const double h = b.height(s);
    const double limit = largest_axial_strain(s);
    if (p.axial_strain_target > limit)
        throw InputError("triaxial.axial_strain_target = " + std::to_string(p.axial_strain_target) +
                         " is beyond what the specimen allows: its height " + std::to_string(h) +
                         " m must stay above 5 largest diameters (" +
                         std::to_string((1.0 - limit) * h) +
                         " m), so the target must be <= " + std::to_string(limit));
}

io::JsonObject run_triaxial(const TriaxialParams& p, const TriaxialRun& run, WaterCoupling* water) {
    check_triaxial(p, run);
    detail::Triaxial t(p, run, water);
    return run_experiment(t);
}

} // namespace dempnm::lab
