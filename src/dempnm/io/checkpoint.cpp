#include "dempnm/io/checkpoint.hpp"

#include "dempnm/core/error.hpp"
#include "dempnm/io/atomic_file.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace dempnm::io {
namespace {

// A field added to one of these structs must be saved and loaded below (and the format version
// bumped), otherwise a restart silently drops it (style anchors C12). The sizes are those of the
// GCC/libstdc++ x86-64 build; other platforms skip the check.
#if defined(__GLIBCXX__) && defined(__x86_64__)
static_assert(sizeof(dem::ParticleStore) == 288, "ParticleStore changed: update io/checkpoint.cpp");
static_assert(sizeof(dem::PairList) == 288, "PairList changed: update io/checkpoint.cpp");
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
// System also holds private members (hooks, per-step scratch, max_displacement2_, the skin cache
// recomputed from the radii when zero) and public non-state (profile_phases, phase_seconds,
// the parallel_min_items knob): a new one must
// either be saved here or be scratch that is rebuilt or zero between steps.
static_assert(sizeof(dem::System) == 1072, "System changed: update io/checkpoint.cpp");
#endif

constexpr std::array<char, 8> magic = {'D', 'E', 'M', 'P', 'N', 'M', 'C', 'K'};
constexpr std::size_t header_bytes = 8 + 4 + 4 + 8; // magic, version, reserved, payload length
constexpr std::size_t trailer_bytes = 8;            // FNV-1a 64 of the payload
// Smallest encoding of a wall (empty name and contact lists): name length, control byte,
// contact_count, four array counts, and 21 (plane) or 11 (cylinder) doubles.
constexpr std::size_t plane_min_bytes = 8 + 1 + 4 + 4 * 8 + 21 * 8;
constexpr std::size_t cylinder_min_bytes = 8 + 1 + 4 + 4 * 8 + 11 * 8;

// FNV-1a, 64 bit (Fowler, Noll, Vo): h = (h XOR byte) * 0x100000001b3, from 0xcbf29ce484222325.
std::uint64_t fnv1a64(const unsigned char* p, std::size_t n) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (std::size_t k = 0; k < n; ++k) {
        h ^= p[k];
        h *= 0x100000001b3ull;
    }
    return h;
}

std::string hex64(std::uint64_t v) {
    char buf[24];
    std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
    return buf;
}

/// Bytes shown as text, non-printable ones as \xNN.
std::string printable(const unsigned char* p, std::size_t n) {
    std::string out;
    for (std::size_t k = 0; k < n; ++k) {
        if (p[k] >= 0x20 && p[k] < 0x7f) {
            out += static_cast<char>(p[k]);
        } else {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02x", p[k]);
            out += buf;
        }
    }
    return out;
}

// --- Little-endian encoding, independent of the host byte order --------------------------------

class Writer {
  public:
    void u8(std::uint8_t v) { buf_.push_back(v); }
    void u32(std::uint32_t v) { le(v, 4); }
    void i32(std::int32_t v) { le(static_cast<std::uint32_t>(v), 4); }
    void u64(std::uint64_t v) { le(v, 8); }
    void i64(std::int64_t v) { le(static_cast<std::uint64_t>(v), 8); }
    void f64(double v) { le(std::bit_cast<std::uint64_t>(v), 8); }
    void vec3(const Vec3& v) {
        f64(v.x());
        f64(v.y());
        f64(v.z());
    }
    void tag(const char (&t)[5]) {
        for (int k = 0; k < 4; ++k)
            u8(static_cast<std::uint8_t>(t[k]));
    }
    void str(const std::string& s) {
        u64(s.size());
        buf_.insert(buf_.end(), s.begin(), s.end());
    }
    void array(const std::vector<double>& v) {
        u64(v.size());
        for (double x : v)
            f64(x);
    }
    void array(const std::vector<Vec3>& v) {
        u64(v.size());
        for (const Vec3& x : v)
            vec3(x);
    }
    void array(const std::vector<std::int32_t>& v) {
        u64(v.size());
        for (std::int32_t x : v)
            i32(x);
    }
    void array(const std::vector<std::int64_t>& v) {
        u64(v.size());
        for (std::int64_t x : v)
            i64(x);
    }
    void array(const std::vector<std::uint8_t>& v) {
        u64(v.size());
        buf_.insert(buf_.end(), v.begin(), v.end());
    }
    void array(const std::vector<std::uint64_t>& v) {
        u64(v.size());
        for (std::uint64_t x : v)
            u64(x);
    }
    std::vector<unsigned char>& bytes() { return buf_; }

  private:
    void le(std::uint64_t v, int n) {
        for (int b = 0; b < n; ++b)
            buf_.push_back(static_cast<unsigned char>(v >> (8 * b)));
    }
    std::vector<unsigned char> buf_;
};

class Reader {
  public:
    Reader(const unsigned char* p, std::size_t n, std::string file)
        : base_(p), pos_(p), end_(p + n), file_(std::move(file)) {}

    [[noreturn]] void fail(const std::string& msg) const { throw InputError(file_ + ": " + msg); }

    std::uint8_t u8(const char* what) { return static_cast<std::uint8_t>(le(1, what)); }
    std::uint32_t u32(const char* what) { return static_cast<std::uint32_t>(le(4, what)); }
    std::int32_t i32(const char* what) { return static_cast<std::int32_t>(u32(what)); }
    std::uint64_t u64(const char* what) { return le(8, what); }
    std::int64_t i64(const char* what) { return static_cast<std::int64_t>(le(8, what)); }
    double f64(const char* what) { return std::bit_cast<double>(le(8, what)); }
    Vec3 vec3(const char* what) {
        const double x = f64(what);
        const double y = f64(what);
        const double z = f64(what);
        return {x, y, z};
    }
    bool flag(const char* what) {
        const std::uint8_t v = u8(what);
        if (v > 1)
            fail(std::string(what) + " is " + std::to_string(v) + ", expected 0 or 1");
        return v == 1;
    }
    void tag(const char (&t)[5]) {
        const std::size_t at = offset();
        need(4, t);
        if (std::memcmp(pos_, t, 4) != 0)
            fail("section '" + printable(pos_, 4) + "' at payload offset " + std::to_string(at) +
                 ", expected section '" + t + "'");
        pos_ += 4;
    }
    /// An element count, checked against the bytes left so that a bad count cannot allocate.
    std::size_t count(const char* what, std::size_t element_bytes) {
        const std::uint64_t n = u64(what);
        const std::size_t left = static_cast<std::size_t>(end_ - pos_);
        if (element_bytes > 0 && n > left / element_bytes)
            fail(std::string(what) + ": count " + std::to_string(n) + " needs " +
                 "more bytes than the " + std::to_string(left) + " left in the payload");
        return static_cast<std::size_t>(n);
    }
    std::string str(const char* what) {
        const std::size_t n = count(what, 1);
        std::string s(reinterpret_cast<const char*>(pos_), n);
        pos_ += n;
        return s;
    }
    void array(std::vector<double>& v, const char* what) {
        v.resize(count(what, 8));
        for (double& x : v)
            x = f64(what);
    }
    void array(std::vector<Vec3>& v, const char* what) {
        v.resize(count(what, 24));
        for (Vec3& x : v)
            x = vec3(what);
    }
    void array(std::vector<std::int32_t>& v, const char* what) {
        v.resize(count(what, 4));
        for (std::int32_t& x : v)
            x = i32(what);
    }
    void array(std::vector<std::int64_t>& v, const char* what) {
        v.resize(count(what, 8));
        for (std::int64_t& x : v)
            x = i64(what);
    }
    void array(std::vector<std::uint8_t>& v, const char* what) {
        v.resize(count(what, 1));
        for (std::uint8_t& x : v)
            x = u8(what);
    }
    void array(std::vector<std::uint64_t>& v, const char* what) {
        v.resize(count(what, 8));
        for (std::uint64_t& x : v)
            x = u64(what);
    }
    std::size_t offset() const { return static_cast<std::size_t>(pos_ - base_); }
    bool at_end() const { return pos_ == end_; }

  private:
    void need(std::size_t n, const char* what) const {
        if (static_cast<std::size_t>(end_ - pos_) < n)
            fail(std::string("payload ends inside ") + what + " at offset " +
                 std::to_string(offset()) + ", expected " + std::to_string(n) + " more bytes");
    }
    std::uint64_t le(int n, const char* what) {
        need(static_cast<std::size_t>(n), what);
        std::uint64_t v = 0;
        for (int b = 0; b < n; ++b)
            v |= static_cast<std::uint64_t>(pos_[b]) << (8 * b);
        pos_ += n;
        return v;
    }
    const unsigned char* base_;
    const unsigned char* pos_;
    const unsigned char* end_;
    std::string file_;
};

// --- Sections ------------------------------------------------------------------------------------

void put_servo(Writer& w, const dem::Servo& s) {
    w.f64(s.target_stress);
    w.f64(s.gain);
    w.f64(s.max_speed);
}

void get_servo(Reader& r, dem::Servo& s) {
    s.target_stress = r.f64("servo.target_stress");
    s.gain = r.f64("servo.gain");
    s.max_speed = r.f64("servo.max_speed");
}

void put_control(Writer& w, dem::WallControl c) {
    w.u8(static_cast<std::uint8_t>(c));
}

dem::WallControl get_control(Reader& r) {
    const std::uint8_t v = r.u8("wall control");
    if (v != static_cast<std::uint8_t>(dem::WallControl::velocity) &&
        v != static_cast<std::uint8_t>(dem::WallControl::servo))
        r.fail("wall control is " + std::to_string(v) + ", expected 0 (velocity) or 1 (servo)");
    return static_cast<dem::WallControl>(v);
}

void put_contacts(Writer& w, const dem::WallContacts& c) {
    w.array(c.particle);
    w.array(c.shear);
    w.array(c.force);
    w.array(c.overlap);
}

void get_contacts(Reader& r, dem::WallContacts& c) {
    r.array(c.particle, "wall contacts.particle");
    r.array(c.shear, "wall contacts.shear");
    r.array(c.force, "wall contacts.force");
    r.array(c.overlap, "wall contacts.overlap");
}

void put_plane(Writer& w, const dem::PlaneWall& p) {
    w.str(p.name);
    w.vec3(p.point);
    w.vec3(p.normal);
    w.vec3(p.velocity);
    put_control(w, p.control);
    put_servo(w, p.servo);
    w.f64(p.area);
    w.vec3(p.force);
    w.f64(p.normal_force);
    w.f64(p.stiffness);
    w.i32(p.contact_count);
    w.vec3(p.displacement_since_build);
    put_contacts(w, p.contacts);
}

void get_plane(Reader& r, dem::PlaneWall& p) {
    p.name = r.str("plane.name");
    p.point = r.vec3("plane.point");
    p.normal = r.vec3("plane.normal");
    p.velocity = r.vec3("plane.velocity");
    p.control = get_control(r);
    get_servo(r, p.servo);
    p.area = r.f64("plane.area");
    p.force = r.vec3("plane.force");
    p.normal_force = r.f64("plane.normal_force");
    p.stiffness = r.f64("plane.stiffness");
    p.contact_count = r.i32("plane.contact_count");
    p.displacement_since_build = r.vec3("plane.displacement_since_build");
    get_contacts(r, p.contacts);
}

void put_cylinder(Writer& w, const dem::CylinderWall& c) {
    w.str(c.name);
    w.f64(c.cx);
    w.f64(c.cy);
    w.f64(c.radius);
    w.f64(c.radial_velocity);
    put_control(w, c.control);
    put_servo(w, c.servo);
    w.f64(c.height);
    w.f64(c.radial_force);
    w.f64(c.stiffness);
    w.i32(c.contact_count);
    w.f64(c.radius_at_build);
    put_contacts(w, c.contacts);
}

void get_cylinder(Reader& r, dem::CylinderWall& c) {
    c.name = r.str("cylinder.name");
    c.cx = r.f64("cylinder.cx");
    c.cy = r.f64("cylinder.cy");
    c.radius = r.f64("cylinder.radius");
    c.radial_velocity = r.f64("cylinder.radial_velocity");
    c.control = get_control(r);
    get_servo(r, c.servo);
    c.height = r.f64("cylinder.height");
    c.radial_force = r.f64("cylinder.radial_force");
    c.stiffness = r.f64("cylinder.stiffness");
    c.contact_count = r.i32("cylinder.contact_count");
    c.radius_at_build = r.f64("cylinder.radius_at_build");
    get_contacts(r, c.contacts);
}

void put_capillary(Writer& w, const dem::System& s) {
    w.tag("CAPL");
    w.f64(s.capillary.suction);
    w.u8(static_cast<std::uint8_t>(s.capillary.rule));
    w.f64(s.capillary.gap_fraction);
    w.array(s.particles.beta);
    w.array(s.pairs.capillary_base);
    w.array(s.pairs.capillary);
    w.array(s.capillary_pairs.key);
    w.array(s.capillary_pairs.value);
}

void get_capillary(Reader& r, dem::System& s) {
    r.tag("CAPL");
    s.capillary.suction = r.f64("capillary.suction");
    const std::uint8_t rule = r.u8("capillary.rule");
    if (rule > static_cast<std::uint8_t>(dem::BetaRule::edge))
        r.fail("capillary.rule is " + std::to_string(rule) + ", expected 0 to 3");
    s.capillary.rule = static_cast<dem::BetaRule>(rule);
    s.capillary.gap_fraction = r.f64("capillary.gap_fraction");
    r.array(s.particles.beta, "particles.beta");
    r.array(s.pairs.capillary_base, "pairs.capillary_base");
    r.array(s.pairs.capillary, "pairs.capillary");
    r.array(s.capillary_pairs.key, "capillary_pairs.key");
    r.array(s.capillary_pairs.value, "capillary_pairs.value");
}

std::vector<unsigned char> encode(const dem::System& s, const std::string& extra) {
    Writer w;
    w.tag("PARM");
    w.f64(s.contact.youngs_modulus);
    w.f64(s.contact.stiffness_ratio);
    w.f64(s.contact.friction);
    w.f64(s.wall_contact.normal_stiffness);
    w.f64(s.wall_contact.stiffness_ratio);
    w.f64(s.wall_contact.friction);
    w.f64(s.integrator.local_damping);
    w.vec3(s.integrator.gravity);
    w.f64(s.integrator.density_scale);
    w.f64(s.integrator.timestep_safety);
    w.f64(s.integrator.fixed_timestep);
    w.i32(s.integrator.timestep_interval);
    w.f64(s.neighbours.skin);
    w.i32(s.neighbours.resort_interval);

    w.tag("CLCK");
    w.i64(s.step_count);
    w.f64(s.time);
    w.f64(s.dt);
    w.i64(s.rebuild_count);
    w.u8(s.list_valid ? 1 : 0);
    w.f64(s.max_displacement2());

    const auto& p = s.particles;
    w.tag("PART");
    w.u64(p.size());
    w.array(p.position);
    w.array(p.velocity);
    w.array(p.angular_velocity);
    w.array(p.force);
    w.array(p.torque);
    w.array(p.radius);
    w.array(p.mass);
    w.array(p.inertia);
    w.array(p.fixed);
    w.array(p.id);
    w.array(s.position_at_build);

    const auto& q = s.pairs;
    w.tag("PAIR");
    w.array(q.i);
    w.array(q.j);
    w.array(q.shear);
    w.array(q.force);
    w.array(q.moment_arm);
    w.array(q.overlap);
    w.array(q.normal_stiffness);
    w.array(q.first_begin);
    w.array(q.second_begin);
    w.array(q.second_pairs);
    put_capillary(w, s);

    w.tag("PLAN");
    w.u64(s.planes.size());
    for (const auto& pl : s.planes)
        put_plane(w, pl);
    w.tag("CYLN");
    w.u64(s.cylinders.size());
    for (const auto& c : s.cylinders)
        put_cylinder(w, c);
    w.tag("FLUD"); // version 3: the pore water's force channel
    w.array(s.particles.fluid_force);
    for (const auto& pl : s.planes)
        w.f64(pl.fluid_tension);
    for (const auto& c : s.cylinders)
        w.f64(c.fluid_tension);
    w.tag("XTRA");
    w.str(extra);
    w.tag("END.");
    return std::move(w.bytes());
}

// --- Consistency of a decoded state (so that a bad file cannot make the engine read out of
// bounds) ---------------------------------------------------------------------------------------

void check_index_array(const Reader& r, const std::vector<Index>& v, std::size_t bound,
                       const std::string& what, const std::string& bound_name) {
    for (std::size_t k = 0; k < v.size(); ++k)
        if (v[k] < 0 || static_cast<std::size_t>(v[k]) >= bound)
            r.fail(what + "[" + std::to_string(k) + "] is " + std::to_string(v[k]) +
                   ", expected an index in [0, " + std::to_string(bound) + ") (" + bound_name +
                   ")");
}

void check_offsets(const Reader& r, const std::vector<Index>& v, std::size_t n, std::size_t total,
                   const std::string& what) {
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

void check_state(const Reader& r, const dem::System& s) {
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

void decode(Reader& r, dem::System& s, std::uint32_t version, std::string* extra) {
    r.tag("PARM");
    s.contact.youngs_modulus = r.f64("contact.youngs_modulus");
    s.contact.stiffness_ratio = r.f64("contact.stiffness_ratio");
    s.contact.friction = r.f64("contact.friction");
    s.wall_contact.normal_stiffness = r.f64("wall_contact.normal_stiffness");
    s.wall_contact.stiffness_ratio = r.f64("wall_contact.stiffness_ratio");
    s.wall_contact.friction = r.f64("wall_contact.friction");
    s.integrator.local_damping = r.f64("integrator.local_damping");
    s.integrator.gravity = r.vec3("integrator.gravity");
    s.integrator.density_scale = r.f64("integrator.density_scale");
    s.integrator.timestep_safety = r.f64("integrator.timestep_safety");
    s.integrator.fixed_timestep = r.f64("integrator.fixed_timestep");
    s.integrator.timestep_interval = r.i32("integrator.timestep_interval");
    s.neighbours.skin = r.f64("neighbours.skin");
    s.neighbours.resort_interval = r.i32("neighbours.resort_interval");

    r.tag("CLCK");
    s.step_count = r.i64("step_count");
    s.time = r.f64("time");
    s.dt = r.f64("dt");
    s.rebuild_count = r.i64("rebuild_count");
    s.list_valid = r.flag("list_valid");
    s.set_max_displacement2(r.f64("max_displacement2"));

    auto& p = s.particles;
    r.tag("PART");
    const std::uint64_t n = r.u64("particle count");
    r.array(p.position, "particles.position");
    if (p.position.size() != n)
        r.fail("particles.position has " + std::to_string(p.position.size()) +
               " entries, expected " + std::to_string(n) + " (particle count)");
    r.array(p.velocity, "particles.velocity");
    r.array(p.angular_velocity, "particles.angular_velocity");
    r.array(p.force, "particles.force");
    r.array(p.torque, "particles.torque");
    r.array(p.radius, "particles.radius");
    r.array(p.mass, "particles.mass");
    r.array(p.inertia, "particles.inertia");
    r.array(p.fixed, "particles.fixed");
    r.array(p.id, "particles.id");
    r.array(s.position_at_build, "position_at_build");

    auto& q = s.pairs;
    r.tag("PAIR");
    r.array(q.i, "pairs.i");
    r.array(q.j, "pairs.j");
    r.array(q.shear, "pairs.shear");
    r.array(q.force, "pairs.force");
    r.array(q.moment_arm, "pairs.moment_arm");
    r.array(q.overlap, "pairs.overlap");
    r.array(q.normal_stiffness, "pairs.normal_stiffness");
    r.array(q.first_begin, "pairs.first_begin");
    r.array(q.second_begin, "pairs.second_begin");
    r.array(q.second_pairs, "pairs.second_pairs");
    if (version >= 2)
        get_capillary(r, s);
    else // version 1: no capillary force, saturated β
        s.particles.beta.assign(s.particles.size(), 1.0);

    r.tag("PLAN");
    s.planes.resize(r.count("plane count", plane_min_bytes));
    for (auto& pl : s.planes)
        get_plane(r, pl);
    r.tag("CYLN");
    s.cylinders.resize(r.count("cylinder count", cylinder_min_bytes));
    for (auto& c : s.cylinders)
        get_cylinder(r, c);
    if (version >= 3) {
        r.tag("FLUD");
        r.array(p.fluid_force, "particles.fluid_force");
        for (auto& pl : s.planes)
            pl.fluid_tension = r.f64("plane.fluid_tension");
        for (auto& c : s.cylinders)
            c.fluid_tension = r.f64("cylinder.fluid_tension");
    }
    if (version >= 2) {
        r.tag("XTRA");
        std::string x = r.str("extra state");
        if (extra)
            *extra = std::move(x);
    } else if (extra) {
        extra->clear();
    }
    r.tag("END.");
    if (!r.at_end())
        r.fail("unexpected data after the last section at payload offset " +
               std::to_string(r.offset()));
    check_state(r, s);
}

} // namespace

void save_checkpoint(const std::filesystem::path& file, const dem::System& s,
                     const std::string& extra) {
    const std::vector<unsigned char> payload = encode(s, extra);
    Writer head;
    for (char c : magic)
        head.u8(static_cast<std::uint8_t>(c));
    head.u32(checkpoint_format_version);
    head.u32(0); // reserved
    head.u64(payload.size());
    Writer tail;
    tail.u64(fnv1a64(payload.data(), payload.size()));

    AtomicFile out(file);
    auto put = [&](const std::vector<unsigned char>& b) {
        out.stream().write(reinterpret_cast<const char*>(b.data()),
                           static_cast<std::streamsize>(b.size()));
    };
    put(head.bytes());
    put(payload);
    put(tail.bytes());
    out.commit();
}

void load_checkpoint(const std::filesystem::path& file, dem::System& s, std::string* extra) {
    const std::string name = file.string();
    std::ifstream in(file, std::ios::binary | std::ios::ate);
    if (!in)
        throw InputError(name + ": cannot open checkpoint file");
    const std::streamoff size = in.tellg();
    std::vector<unsigned char> bytes(size > 0 ? static_cast<std::size_t>(size) : 0);
    in.seekg(0);
    in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (size < 0 || !in)
        throw InputError(name + ": read error in checkpoint file");

    Reader head(bytes.data(), std::min(bytes.size(), header_bytes), name);
    if (bytes.size() >= magic.size() && std::memcmp(bytes.data(), magic.data(), magic.size()) != 0)
        head.fail("not a dempnm checkpoint: the file starts with '" +
                  printable(bytes.data(), magic.size()) + "', expected the magic '" +
                  std::string(magic.data(), magic.size()) + "'");
    if (bytes.size() < header_bytes)
        head.fail("truncated checkpoint: the file has " + std::to_string(bytes.size()) +
                  " bytes, expected at least the " + std::to_string(header_bytes) + "-byte header");
    for (std::size_t k = 0; k < magic.size(); ++k)
        head.u8("magic");
    const std::uint32_t version = head.u32("format version");
    if (version < 1 || version > checkpoint_format_version)
        head.fail("checkpoint format version " + std::to_string(version) +
                  " is not supported, expected version 1 to " +
                  std::to_string(checkpoint_format_version));
    const std::uint32_t reserved = head.u32("reserved word");
    if (reserved != 0)
        head.fail("reserved header word is " + std::to_string(reserved) + ", expected 0");
    const std::uint64_t length = head.u64("payload length");
    const std::size_t available = bytes.size() - header_bytes;
    if (available < trailer_bytes || length > available - trailer_bytes)
        head.fail("truncated checkpoint: the file has " + std::to_string(bytes.size()) +
                  " bytes, expected " + std::to_string(header_bytes) + " + " +
                  std::to_string(length) + " (payload) + " + std::to_string(trailer_bytes) +
                  " (checksum)");
    if (length != available - trailer_bytes)
        head.fail("the file has " + std::to_string(available - trailer_bytes - length) +
                  " bytes after the checksum, expected it to end there");

    const unsigned char* payload = bytes.data() + header_bytes;
    Reader tail(payload + length, trailer_bytes, name);
    const std::uint64_t stored = tail.u64("checksum");
    const std::uint64_t computed = fnv1a64(payload, static_cast<std::size_t>(length));
    if (stored != computed)
        tail.fail("checksum mismatch: stored " + hex64(stored) + ", computed " + hex64(computed) +
                  " (FNV-1a 64 of the payload); the file is corrupted");

    Reader body(payload, static_cast<std::size_t>(length), name);
    dem::System t;
    std::string x;
    decode(body, t, version, &x);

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
