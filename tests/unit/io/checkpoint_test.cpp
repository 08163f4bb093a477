// Restart exactness (style anchors C8 item 8): 2N steps and N steps + checkpoint + load into a
// fresh System + N steps are bit-identical; damaged checkpoints are refused with an InputError.
#include "dempnm/core/error.hpp"
#include "dempnm/dem/measure.hpp"
#include "dempnm/dem/system.hpp"
#include "dempnm/io/checkpoint.hpp"

#include "../dem/test_packings.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
using dempnm::InputError;
using dempnm::Vec3;
using namespace dempnm::dem;
using dempnm::io::load_checkpoint;
using dempnm::io::save_checkpoint;
using dempnm::test::mould;
using dempnm::test::same_bits;

namespace {

class TempDir {
  public:
    TempDir() {
        path_ =
            fs::temp_directory_path() / ("dempnm_checkpoint_test_" + std::to_string(::getpid()));
        fs::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    fs::path operator/(const std::string& name) const { return path_ / name; }

  private:
    fs::path path_;
};

std::vector<char> read_bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& p, const std::vector<char>& b) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(b.data(), static_cast<std::streamsize>(b.size()));
}

bool same_double(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

void expect_contacts_equal(const WallContacts& a, const WallContacts& b) {
    EXPECT_EQ(a.particle, b.particle);
    EXPECT_TRUE(same_bits(a.shear, b.shear));
    EXPECT_TRUE(same_bits(a.force, b.force));
    EXPECT_TRUE(same_bits(a.overlap, b.overlap));
}

/// Every piece of state, bit for bit.
void expect_identical(const System& a, const System& b) {
    const auto &p = a.particles, &q = b.particles;
    EXPECT_TRUE(same_bits(p.position, q.position));
    EXPECT_TRUE(same_bits(p.velocity, q.velocity));
    EXPECT_TRUE(same_bits(p.angular_velocity, q.angular_velocity));
    EXPECT_TRUE(same_bits(p.force, q.force));
    EXPECT_TRUE(same_bits(p.torque, q.torque));
    EXPECT_TRUE(same_bits(p.radius, q.radius));
    EXPECT_TRUE(same_bits(p.mass, q.mass));
    EXPECT_TRUE(same_bits(p.inertia, q.inertia));
    EXPECT_EQ(p.fixed, q.fixed);
    EXPECT_EQ(p.id, q.id);
    EXPECT_EQ(a.pairs.i, b.pairs.i);
    EXPECT_EQ(a.pairs.j, b.pairs.j);
    EXPECT_TRUE(same_bits(a.pairs.shear, b.pairs.shear));
    EXPECT_TRUE(same_bits(a.pairs.force, b.pairs.force));
    EXPECT_TRUE(same_bits(a.pairs.moment_arm, b.pairs.moment_arm));
    EXPECT_TRUE(same_bits(a.pairs.overlap, b.pairs.overlap));
    EXPECT_TRUE(same_bits(a.pairs.normal_stiffness, b.pairs.normal_stiffness));
    EXPECT_EQ(a.pairs.first_begin, b.pairs.first_begin);
    EXPECT_EQ(a.pairs.second_begin, b.pairs.second_begin);
    EXPECT_EQ(a.pairs.second_pairs, b.pairs.second_pairs);
    ASSERT_EQ(a.planes.size(), b.planes.size());
    for (std::size_t w = 0; w < a.planes.size(); ++w) {
        const auto &x = a.planes[w], &y = b.planes[w];
        EXPECT_EQ(x.name, y.name);
        EXPECT_EQ(x.point, y.point);
        EXPECT_EQ(x.normal, y.normal);
        EXPECT_EQ(x.velocity, y.velocity);
        EXPECT_EQ(x.control, y.control);
        EXPECT_TRUE(same_double(x.servo.target_stress, y.servo.target_stress));
        EXPECT_TRUE(same_double(x.normal_force, y.normal_force));
        EXPECT_TRUE(same_double(x.stiffness, y.stiffness));
        EXPECT_EQ(x.force, y.force);
        EXPECT_EQ(x.contact_count, y.contact_count);
        EXPECT_EQ(x.displacement_since_build, y.displacement_since_build);
        expect_contacts_equal(x.contacts, y.contacts);
    }
    ASSERT_EQ(a.cylinders.size(), b.cylinders.size());
    for (std::size_t w = 0; w < a.cylinders.size(); ++w) {
        const auto &x = a.cylinders[w], &y = b.cylinders[w];
        EXPECT_TRUE(same_double(x.radius, y.radius));
        EXPECT_TRUE(same_double(x.radial_velocity, y.radial_velocity));
        EXPECT_TRUE(same_double(x.radial_force, y.radial_force));
        EXPECT_TRUE(same_double(x.radius_at_build, y.radius_at_build));
        EXPECT_EQ(x.contact_count, y.contact_count);
        expect_contacts_equal(x.contacts, y.contacts);
    }
    EXPECT_EQ(a.step_count, b.step_count);
    EXPECT_TRUE(same_double(a.time, b.time));
    EXPECT_TRUE(same_double(a.dt, b.dt));
    EXPECT_EQ(a.rebuild_count, b.rebuild_count);
    EXPECT_TRUE(same_bits(a.position_at_build, b.position_at_build));
    EXPECT_EQ(a.list_valid, b.list_valid);
    EXPECT_TRUE(same_double(a.max_displacement2(), b.max_displacement2()));
}

struct CountingHook : ForceHook {
    int calls = 0;
    void compute(const ParticleStore&) override { ++calls; }
    void add_particle_forces(std::span<Vec3>, std::span<Vec3>, std::size_t,
                             std::size_t) const override {}
};

TEST(Checkpoint, RestartIsBitIdentical) {
    TempDir dir;
    const int half = 300;
    System straight = mould();
    straight.run(2 * half);

    System first = mould();
    first.run(half);
    const auto rebuilds_first_half = first.rebuild_count;
    const double dt_first_half = first.dt;
    save_checkpoint(dir / "step.ckpt", first);

    System resumed; // fresh, as after a restart of the program
    CountingHook hook;
    resumed.add_hook(&hook);
    load_checkpoint(dir / "step.ckpt", resumed);
    expect_identical(resumed, first);
    resumed.run(half);
    EXPECT_EQ(hook.calls, half) << "hooks of the loading System are kept";

    EXPECT_GE(rebuilds_first_half, 2) << "rebuilds in the first half";
    EXPECT_GE(resumed.rebuild_count, rebuilds_first_half + 2) << "and in the second";
    EXPECT_NE(resumed.dt, dt_first_half) << "the timestep was recomputed after the restart";
    EXPECT_GT(resumed.planes[1].contact_count + resumed.cylinders[0].contact_count, 0);
    expect_identical(resumed, straight);
}

TEST(Checkpoint, SaveOfLoadedStateIsByteIdentical) {
    TempDir dir;
    System s = mould();
    s.run(120);
    save_checkpoint(dir / "a.ckpt", s);
    System t;
    load_checkpoint(dir / "a.ckpt", t);
    save_checkpoint(dir / "b.ckpt", t);
    EXPECT_EQ(read_bytes(dir / "a.ckpt"), read_bytes(dir / "b.ckpt"));
    // A state that never ran (no list yet) round-trips too.
    System fresh = mould();
    save_checkpoint(dir / "c.ckpt", fresh);
    System u;
    load_checkpoint(dir / "c.ckpt", u);
    expect_identical(u, fresh);
    // Six bare walls and nothing else: the smallest wall records.
    System walls;
    dempnm::test::add_box_walls(walls, Vec3::Zero(), Vec3::Ones());
    walls.planes[2].name.clear();
    save_checkpoint(dir / "d.ckpt", walls);
    System v;
    load_checkpoint(dir / "d.ckpt", v);
    expect_identical(v, walls);
    save_checkpoint(dir / "e.ckpt", System{});
    load_checkpoint(dir / "e.ckpt", v);
    EXPECT_EQ(v.particles.size(), 0u);
    EXPECT_TRUE(v.planes.empty());
}

/// Loads `bytes` written to a file and expects an InputError whose message names the file and
/// contains `what`; the target System must be left as it was.
void expect_refused(const TempDir& dir, const std::vector<char>& bytes, const std::string& what) {
    const fs::path file = dir / "bad.ckpt";
    write_bytes(file, bytes);
    System s = mould();
    const System before = s;
    try {
        load_checkpoint(file, s);
        ADD_FAILURE() << "no error for a file that should be refused for: " << what;
    } catch (const InputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
        EXPECT_NE(msg.find(what), std::string::npos) << msg;
    }
    expect_identical(s, before);
}

TEST(Checkpoint, DamagedFilesAreRefused) {
    TempDir dir;
    System s = mould();
    s.run(50);
    save_checkpoint(dir / "good.ckpt", s);
    const std::vector<char> good = read_bytes(dir / "good.ckpt");
    ASSERT_GT(good.size(), 1000u);

    std::vector<char> b = good;
    b[good.size() / 2] ^= 0x10; // one flipped bit in the payload
    expect_refused(dir, b, "checksum");

    b = good;
    b[good.size() - 1] ^= 0x01; // in the stored checksum
    expect_refused(dir, b, "checksum");

    expect_refused(dir, std::vector<char>(good.begin(), good.end() - 100), "truncated");
    expect_refused(dir, std::vector<char>(good.begin(), good.begin() + 12), "truncated");
    expect_refused(dir, {}, "truncated");

    b = good;
    b.push_back('x');
    expect_refused(dir, b, "after the checksum");

    b = good;
    b[0] = 'X';
    expect_refused(dir, b, "magic");
    expect_refused(dir, {'x', ',', 'y', ',', 'z', ',', 'r', '\n', '0'}, "magic");

    b = good;
    b[8] = 9; // format version (little-endian u32 at offset 8)
    expect_refused(dir, b, "version 9");

    System t;
    EXPECT_THROW(load_checkpoint(dir / "missing.ckpt", t), InputError);
}

/// FNV-1a 64 (docs/file-formats.md), to forge a file with a valid checksum.
std::uint64_t fnv1a64(const char* p, std::size_t n) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (std::size_t k = 0; k < n; ++k) {
        h ^= static_cast<unsigned char>(p[k]);
        h *= 0x100000001b3ull;
    }
    return h;
}

TEST(Checkpoint, InconsistentContentIsRefusedDespiteChecksum) {
    TempDir dir;
    System s = mould();
    s.run(20);
    save_checkpoint(dir / "good.ckpt", s);
    const std::vector<char> good = read_bytes(dir / "good.ckpt");
    // Layout (docs/file-formats.md): 24-byte header; payload "PARM" + 120 bytes, "CLCK" +
    // step_count, time, dt, rebuild_count (8 bytes each), then the list_valid byte.
    const std::size_t header = 24, list_valid = header + 4 + 120 + 4 + 32;
    ASSERT_EQ(std::string(good.data() + header, 4), "PARM");
    ASSERT_EQ(std::string(good.data() + header + 124, 4), "CLCK");
    ASSERT_EQ(good[list_valid], 1);
    auto forge = [&](std::vector<char> b) {
        const std::size_t payload = b.size() - header - 8;
        std::uint64_t h = fnv1a64(b.data() + header, payload);
        for (int k = 0; k < 8; ++k)
            b[header + payload + k] = static_cast<char>(h >> (8 * k));
        return b;
    };
    std::vector<char> b = good;
    b[list_valid] = 7;
    expect_refused(dir, forge(b), "list_valid is 7");
    b = good;
    b[header + 124] = 'X'; // section tag
    expect_refused(dir, forge(b), "expected section 'CLCK'");
}

} // namespace
