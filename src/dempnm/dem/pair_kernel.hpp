#pragma once
// The pair kernel of the engine: the linear contact law (linear_law.hpp) for a block of Verlet
// pairs, on raw arrays. Pairs are taken in groups of `pair_group` consecutive pairs and every group
// is computed by the same instruction sequence wherever it falls in a thread's share, so the
// results do not depend on the thread count. Pairs not in contact get zero force, moment arm,
// overlap and shear spring; a pair within the capillary range gets its attraction (if on).
//
// Three implementations of the same law, chosen once at run time from the CPU (pair_kernel_isa):
//  - avx512: a group is one 8-lane vector (AVX-512F/VL), two groups side by side while two are
//    left: gathers of the two particles, masks for contact / spring rotation / sliding, and
//    reciprocal square roots refined by Newton steps to the last bit or two instead of divisions
//    and square roots;
//  - avx2: a group is two 4-lane vectors side by side (AVX2 + FMA), the same masks as blends,
//    exact square roots and divisions for the spring's rescales;
//  Both vector kernels compile the one law of pair_law_body.inc for their own types; side by side,
//  the core overlaps the groups' dependency chains, which one at a time it cannot.
//  - portable: the branch-free loop that the compiler vectorises for the build's target.
// The vector kernels are compiled for their instruction set whatever the build's -march, so one
// binary runs the best kernel on every x86-64 CPU. The environment variable DEMPNM_PAIR_KERNEL
// (portable | avx2 | avx512) forces one (an error if this CPU cannot run it). The kernels agree
// with the reference law to a few ulps, not bit for bit with each other: a run is bit-identical
// across thread counts and restarts for one kernel, and names its kernel in its summary.
#include "dempnm/core/types.hpp"
#include "dempnm/dem/linear_law.hpp"

#include <cstddef>
#include <string>

namespace dempnm::dem {

struct PairKernelArgs {
    // particles (x, y, z interleaved)
    const double* position = nullptr;
    const double* velocity = nullptr;
    const double* angular_velocity = nullptr;
    const double* radius = nullptr;
    // pairs
    const Index* i = nullptr;
    const Index* j = nullptr;
    const double* normal_stiffness = nullptr;
    double* shear = nullptr; ///< in: spring of the last step; out: updated (x, y, z interleaved)
    double* force = nullptr; ///< out: force on i (x, y, z interleaved)
    double* moment_arm = nullptr; ///< out: n × F_shear (x, y, z interleaved)
    double* overlap = nullptr;    ///< out: overlap, 0 when not in contact
    // law
    double friction = 0.0;    ///< μ
    double shear_ratio = 0.0; ///< ks / kn
    double dt = 0.0;          ///< [s]
    /// The law's friction and shear ratio (the stiffnesses are per pair, normal_stiffness).
    void set_law(const LinearLaw& law) {
        friction = law.friction;
        shear_ratio = law.shear_ratio();
    }
    // capillary attraction (capillary_law.hpp); off when capillary_base is null
    const double* capillary_base = nullptr; ///< s π r_min² β_c of each pair [N]
    double* capillary = nullptr;            ///< out: attraction applied, 0 out of range [N]
    /// The attraction acts where the surface gap < capillary_gap_fraction · r_min (contacts:
    /// 0); it is added to the force on i along n (towards j), with no moment.
    double capillary_gap_fraction = 0.0;
};

/// Pairs per group: thread shares are whole groups.
constexpr std::size_t pair_group = 8;

/// The contact law for pairs [first, last); `first` must be a multiple of pair_group and `last` a
/// multiple of it or the pair count.
void linear_pair_forces(const PairKernelArgs& args, std::size_t first, std::size_t last);

/// The instruction sets a pair kernel is written for.
enum class PairKernelIsa { portable, avx2, avx512 };

using PairKernelFunction = void (*)(const PairKernelArgs&, std::size_t, std::size_t);

/// "portable", "avx2", "avx512".
const char* pair_kernel_name(PairKernelIsa isa);

/// The kernel of that name; an InputError naming `where`, the text and the choices otherwise.
PairKernelIsa parse_pair_kernel(const std::string& text, const std::string& where);

/// Whether this binary holds the kernel and this CPU can run it.
bool pair_kernel_available(PairKernelIsa isa);

/// The kernel's function (an InputError when it is not available here).
PairKernelFunction pair_kernel_function(PairKernelIsa isa);

/// The kernel that linear_pair_forces runs: DEMPNM_PAIR_KERNEL if set (an InputError if that one
/// is not available), else the best one available. Chosen at the first call.
PairKernelIsa active_pair_kernel();

/// Makes linear_pair_forces run `isa` from now on (an InputError when it is not available).
void select_pair_kernel(PairKernelIsa isa);

/// The implementations behind it (for tests and benchmarks; call only where available).
void linear_pair_forces_portable(const PairKernelArgs& args, std::size_t first, std::size_t last);
void linear_pair_forces_avx2(const PairKernelArgs& args, std::size_t first, std::size_t last);
void linear_pair_forces_avx512(const PairKernelArgs& args, std::size_t first, std::size_t last);

} // namespace dempnm::dem
