#include "dempnm/io/checkpoint.hpp"

#include "dempnm/core/error.hpp"
#include "dempnm/io/archive.hpp"

#include <string>
#include <vector>

namespace dempnm::io {
namespace {

// A field added to one of these structs must be saved and loaded below (and the format version
// bumped), otherwise a restart silently drops it (style anchors C12). The sizes are those of the
// GCC/libstdc++ x86-64 build; other platforms skip the check.
#if defined(__GLIBCXX__) && defined(__x86_64__)
static_assert(sizeof(dem::ParticleStore) == 288, "ParticleStore changed: update io/checkpoint.cpp");
static_assert(sizeof(dem::PairList) == 336, "PairList changed: update io/checkpoint.cpp");
static_assert(sizeof(dem::WallContacts) == 96, "WallContacts changed: update io/checkpoint.cpp");
static_assert(sizeof(dem::Servo) == 24, "Servo changed: update io/checkpoint.cpp");
static_assert(sizeof(dem::PlaneWall) == 328, "PlaneWall changed: update io/checkpoint.cpp");
// PlaneWall::servo_feed_velocity is set by the driver before each chunk: not saved.
// CylinderWall::servo_feed_velocity is set by the driver before each chunk: not saved.
static_assert(sizeof(dem::CylinderWall) == 248, "CylinderWall changed: update io/checkpoint.cpp");
static_assert(sizeof(dem::ContactParams) == 24, "ContactParams changed: update io/checkpoint.cpp");
static_assert(sizeof(dem::WallContactParams) == 24,
              "WallContactParams changed: update io/checkpoint.cpp");
// IntegratorParams::damping_strain_rate / damping_origin are set by the driver before each chunk
// (lab/triaxial keeps what it needs in its own state): not saved.
static_assert(sizeof(dem::IntegratorParams) == 112,
              "IntegratorParams changed: update io/checkpoint.cpp");
// NeighbourParams::parallel_min_items is a tuning knob that does not change results: not saved.
static_assert(sizeof(dem::NeighbourParams) == 24,
              "NeighbourParams changed: update io/checkpoint.cpp");
// System also holds private members (hooks, the attraction rows, per-step scratch,
// max_displacement2_, the skin cache recomputed from the radii when zero, the threads' shares
// that follow their measured speed and do not change results, the flag that run() uses to store
// the resultants at its last step only) and public non-state
// (profile_phases, phase_seconds, the parallel_min_items knob): a new one must either be saved here
// or be scratch that is rebuilt or zero between steps.
static_assert(sizeof(dem::System) == 1272, "System changed: update io/checkpoint.cpp");
#endif

constexpr ArchiveKind checkpoint_kind{"DEMPNMCK", 1, checkpoint_format_version, "checkpoint"};
// Smallest encoding of a wall (empty name and contact lists): name length, control byte,
// contact_count, four array counts, and 21 (plane) or 11 (cylinder) doubles.
constexpr std::size_t plane_min_bytes = 8 + 1 + 4 + 4 * 8 + 21 * 8;
constexpr std::size_t cylinder_min_bytes = 8 + 1 + 4 + 4 * 8 + 11 * 8;

// --- The field lists (core/archive.hpp): one per type, both directions --------------------------

template <class A> void fields(A& a, dem::Servo& s) {
    a("servo.target_stress", s.target_stress);
    a("servo.gain", s.gain);
    a("servo.max_speed", s.max_speed);
}

template <class A> void fields(A& a, dem::WallContacts& c) {
    a("wall contacts.particle", c.particle);
    a("wall contacts.shear", c.shear);
    a("wall contacts.force", c.force);
    a("wall contacts.overlap", c.overlap);
}

template <class A> void fields(A& a, dem::PlaneWall& p) {
    a("plane.name", p.name);
    a("plane.point", p.point);
    a("plane.normal", p.normal);
    a("plane.velocity", p.velocity);
    a.enumeration("wall control", p.control, dem::WallControl::servo);
    fields(a, p.servo);
    a("plane.area", p.area);
    a("plane.force", p.force);
    a("plane.normal_force", p.normal_force);
    a("plane.stiffness", p.stiffness);
    a("plane.contact_count", p.contact_count);
    a("plane.displacement_since_build", p.displacement_since_build);
    fields(a, p.contacts);
}

template <class A> void fields(A& a, dem::CylinderWall& c) {
    a("cylinder.name", c.name);
    a("cylinder.cx", c.cx);
    a("cylinder.cy", c.cy);
    a("cylinder.radius", c.radius);
    a("cylinder.radial_velocity", c.radial_velocity);
    a.enumeration("wall control", c.control, dem::WallControl::servo);
    fields(a, c.servo);
    a("cylinder.height", c.height);
    a("cylinder.radial_force", c.radial_force);
    a("cylinder.stiffness", c.stiffness);
    a("cylinder.contact_count", c.contact_count);
    a("cylinder.radius_at_build", c.radius_at_build);
    fields(a, c.contacts);
}

template <class A> void capillary_fields(A& a, dem::System& s) {
    a.tag("CAPL");
    a("capillary.suction", s.capillary.suction);
    a.enumeration("capillary.rule", s.capillary.rule, dem::BetaRule::edge);
    a("capillary.gap_fraction", s.capillary.gap_fraction);
    a("particles.beta", s.particles.beta);
    a("pairs.capillary_base", s.pairs.capillary_base);
    a("pairs.capillary", s.pairs.capillary);
    a("capillary_pairs.key", s.capillary_pairs.key);
    a("capillary_pairs.value", s.capillary_pairs.value);
}

/// The payload: the whole System and the higher layer's opaque state `extra` (versions 2 and up).
template <class A> void fields(A& a, dem::System& s, std::string& extra) {
    a.tag("PARM");
    a("contact.youngs_modulus", s.contact.youngs_modulus);
    a("contact.stiffness_ratio", s.contact.stiffness_ratio);
    a("contact.friction", s.contact.friction);
    a("wall_contact.normal_stiffness", s.wall_contact.normal_stiffness);
    a("wall_contact.stiffness_ratio", s.wall_contact.stiffness_ratio);
    a("wall_contact.friction", s.wall_contact.friction);
    a("integrator.local_damping", s.integrator.local_damping);
    a("integrator.gravity", s.integrator.gravity);
    a("integrator.density_scale", s.integrator.density_scale);
    a("integrator.timestep_safety", s.integrator.timestep_safety);
    a("integrator.fixed_timestep", s.integrator.fixed_timestep);
    a("integrator.timestep_interval", s.integrator.timestep_interval);
    a("neighbours.skin", s.neighbours.skin);
    a("neighbours.resort_interval", s.neighbours.resort_interval);

    a.tag("CLCK");
    a("step_count", s.step_count);
    a("time", s.time);
    a("dt", s.dt);
    a("rebuild_count", s.rebuild_count);
    a.flag("list_valid", s.list_valid);
    double displacement2 = s.max_displacement2();
    a("max_displacement2", displacement2);
    if constexpr (A::reading)
        s.set_max_displacement2(displacement2);

    auto& p = s.particles;
    a.tag("PART");
    std::uint64_t n = p.size();
    a("particle count", n);
    a("particles.position", p.position);
    if constexpr (A::reading)
        if (p.position.size() != n)
            a.fail("particles.position has " + std::to_string(p.position.size()) +
                   " entries, expected " + std::to_string(n) + " (particle count)");
    a("particles.velocity", p.velocity);
    a("particles.angular_velocity", p.angular_velocity);
    a("particles.force", p.force);
    a("particles.torque", p.torque);
    a("particles.radius", p.radius);
    a("particles.mass", p.mass);
    a("particles.inertia", p.inertia);
    a("particles.fixed", p.fixed);
    a("particles.id", p.id);
    a("position_at_build", s.position_at_build);

    auto& q = s.pairs;
    a.tag("PAIR");
    a("pairs.i", q.i);
    a("pairs.j", q.j);
    a("pairs.shear", q.shear);
    a("pairs.force", q.force);
    a("pairs.moment_arm", q.moment_arm);
    a("pairs.overlap", q.overlap);
    a("pairs.normal_stiffness", q.normal_stiffness);
    a("pairs.first_begin", q.first_begin);
    a("pairs.second_begin", q.second_begin);
    a("pairs.second_pairs", q.second_pairs);
    if (a.version() >= 2)
        capillary_fields(a, s);
    else // version 1: no capillary force, saturated β
        p.beta.assign(p.size(), 1.0);

    a.tag("PLAN");
    a.list("plane count", s.planes, plane_min_bytes, [&](dem::PlaneWall& w) { fields(a, w); });
    a.tag("CYLN");
    a.list("cylinder count", s.cylinders, cylinder_min_bytes,
           [&](dem::CylinderWall& c) { fields(a, c); });
    if (a.version() >= 3) { // the pore water's force channel
        a.tag("FLUD");
        a("particles.fluid_force", p.fluid_force);
        for (auto& w : s.planes)
            a("plane.fluid_tension", w.fluid_tension);
        for (auto& c : s.cylinders)
            a("cylinder.fluid_tension", c.fluid_tension);
    }
    if (a.version() >= 4) { // the attraction laws' per-pair history (dem/attraction.hpp)
        a.tag("HIST");
        auto& h = q.history;
        const std::size_t columns = a.size("history columns", h.size(), 16);
        h.name.resize(columns);
        h.column.resize(columns);
        for (std::size_t c = 0; c < columns; ++c) {
            a("history column name", h.name[c]);
            a("history column", h.column[c]);
        }
    }
    if (a.version() >= 2) {
        a.tag("XTRA");
        a("extra state", extra);
    }
    a.tag("END.");
}

// --- Consistency of a decoded state (so that a bad file cannot make the engine read out of
// bounds) ---------------------------------------------------------------------------------------

void check_index_array(const ArchiveReader& r, const std::vector<Index>& v, std::size_t bound,
                       const std::string& what, const std::string& bound_name) {
    for (std::size_t k = 0; k < v.size(); ++k)
        if (v[k] < 0 || static_cast<std::size_t>(v[k]) >= bound)
            r.fail(what + "[" + std::to_string(k) + "] is " + std::to_string(v[k]) +
                   ", expected an index in [0, " + std::to_string(bound) + ") (" + bound_name +
                   ")");
}

void check_offsets(const ArchiveReader& r, const std::vector<Index>& v, std::size_t n,
                   std::size_t total, const std::string& what) {
    if (v.size() != n + 1)
        r.fail(what + " has " + std::to_string(v.size()) + " entries, expected " +
               std::to_string(n + 1) + " (particles + 1)");
    if (v.front() != 0 || static_cast<std::size_t>(v.back()) != total)
        r.fail(what + " runs from " + std::to_string(v.front()) + " to " +
               std::to_string(v.back()) + ", expected 0 to " + std::to_string(total) +
               " (the pair count)");
    for (std::size_t k = 0; k + 1 < v.size(); ++k)
        if (v[k + 1] < v[k])
            r.fail(what + " decreases at entry " + std::to_string(k));
}

void check_state(const ArchiveReader& r, const dem::System& s) {
    const std::size_t n = s.particles.size();
    const auto& p = s.particles;
    auto same = [&](std::size_t size, const char* what, std::size_t expected, const char* of) {
        if (size != expected)
            r.fail(std::string(what) + " has " + std::to_string(size) + " entries, expected " +
                   std::to_string(expected) + " (" + of + ")");
    };
    same(p.position.size(), "particles.position", n, "particle count");
    same(p.velocity.size(), "particles.velocity", n, "particle count");
    same(p.angular_velocity.size(), "particles.angular_velocity", n, "particle count");
    same(p.force.size(), "particles.force", n, "particle count");
    same(p.torque.size(), "particles.torque", n, "particle count");
    same(p.mass.size(), "particles.mass", n, "particle count");
    same(p.inertia.size(), "particles.inertia", n, "particle count");
    same(p.fixed.size(), "particles.fixed", n, "particle count");
    same(p.id.size(), "particles.id", n, "particle count");

    const auto& q = s.pairs;
    const std::size_t np = q.i.size();
    same(q.j.size(), "pairs.j", np, "pair count");
    same(q.shear.size(), "pairs.shear", np, "pair count");
    same(q.force.size(), "pairs.force", np, "pair count");
    same(q.moment_arm.size(), "pairs.moment_arm", np, "pair count");
    same(q.overlap.size(), "pairs.overlap", np, "pair count");
    same(q.normal_stiffness.size(), "pairs.normal_stiffness", np, "pair count");
    same(p.beta.size(), "particles.beta", n, "particle count");
    if (!p.fluid_force.empty())
        same(p.fluid_force.size(), "particles.fluid_force", n, "particle count");
    // (capillary alone: the channel of a hook's bridges, without the engine's attraction)
    if (!q.capillary_base.empty())
        same(q.capillary_base.size(), "pairs.capillary_base", np, "pair count");
    if (!q.capillary_base.empty() || !q.capillary.empty())
        same(q.capillary.size(), "pairs.capillary", np, "pair count");
    for (std::size_t c = 0; c < q.history.size(); ++c)
        same(q.history.column[c].size(), ("pairs.history '" + q.history.name[c] + "'").c_str(), np,
             "pair count");
    same(s.capillary_pairs.value.size(), "capillary_pairs.value", s.capillary_pairs.key.size(),
         "capillary_pairs.key count");
    check_index_array(r, q.i, n, "pairs.i", "particle count");
    check_index_array(r, q.j, n, "pairs.j", "particle count");
    for (std::size_t k = 0; k < np; ++k)
        if (q.i[k] >= q.j[k])
            r.fail("pair " + std::to_string(k) + " is (" + std::to_string(q.i[k]) + ", " +
                   std::to_string(q.j[k]) + "), expected i < j");
    // The engine uses the CSR arrays without rebuilding when the list is marked valid.
    if ((s.list_valid && n > 0) || !q.first_begin.empty() || !q.second_begin.empty() ||
        !q.second_pairs.empty()) {
        check_offsets(r, q.first_begin, n, np, "pairs.first_begin");
        check_offsets(r, q.second_begin, n, np, "pairs.second_begin");
        same(q.second_pairs.size(), "pairs.second_pairs", np, "pair count");
        check_index_array(r, q.second_pairs, np, "pairs.second_pairs", "pair count");
    }

    auto contacts = [&](const dem::WallContacts& c, const std::string& wall) {
        const std::size_t m = c.particle.size();
        if (c.shear.size() != m || c.force.size() != m || c.overlap.size() != m)
            r.fail("contacts of wall '" + wall + "' have " + std::to_string(m) + " particles, " +
                   std::to_string(c.shear.size()) + " shear, " + std::to_string(c.force.size()) +
                   " force and " + std::to_string(c.overlap.size()) +
                   " overlap entries, expected the same count");
        check_index_array(r, c.particle, n, "contacts of wall '" + wall + "'", "particle count");
    };
    for (const auto& w : s.planes)
        contacts(w.contacts, w.name);
    for (const auto& c : s.cylinders)
        contacts(c.contacts, c.name);
}

} // namespace

void save_checkpoint(const std::filesystem::path& file, const dem::System& s,
                     const std::string& extra) {
    ArchiveWriter w(checkpoint_format_version);
    fields(w, const_cast<dem::System&>(s), const_cast<std::string&>(extra)); // a writer only reads
    write_archive_file(file, checkpoint_kind, checkpoint_format_version, w.bytes());
}

void load_checkpoint(const std::filesystem::path& file, dem::System& s, std::string* extra) {
    const ArchivePayload payload = read_archive_file(file, checkpoint_kind);
    ArchiveReader r(payload.bytes, file.string(), payload.version);
    dem::System t;
    std::string x;
    fields(r, t, x);
    r.expect_end();
    check_state(r, t);

    // Commit: nothing above touched `s`; its hooks stay.
    s.particles = std::move(t.particles);
    s.planes = std::move(t.planes);
    s.cylinders = std::move(t.cylinders);
    s.pairs = std::move(t.pairs);
    s.contact = t.contact;
    s.wall_contact = t.wall_contact;
    s.integrator = t.integrator;
    s.neighbours = t.neighbours;
    s.capillary = t.capillary;
    s.capillary_pairs = std::move(t.capillary_pairs);
    s.step_count = t.step_count;
    s.time = t.time;
    s.dt = t.dt;
    s.rebuild_count = t.rebuild_count;
    s.position_at_build = std::move(t.position_at_build);
    s.list_valid = t.list_valid;
    s.set_max_displacement2(t.max_displacement2());
    if (extra)
        *extra = std::move(x);
}

} // namespace dempnm::io
