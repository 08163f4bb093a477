#pragma once
// The pair kernel of the engine: the linear contact law (contact_law.hpp) for a block of Verlet
// pairs, on raw arrays. Pairs are taken in groups of `pair_group` consecutive pairs and every group
// is computed by the same instruction sequence wherever it falls in a thread's share, so the
// results do not depend on the thread count. Pairs not in contact get zero force, moment arm,
// overlap and shear spring; a pair within the capillary range gets its attraction (if on).
//
// With AVX-512 (a -march=native build on a machine that has it) a group is one 8-lane vector:
// gathers of the two particles, masks for contact / spring rotation / sliding, and reciprocal
// square roots refined by Newton steps to the last bit or two instead of divisions and square
// roots. Otherwise the portable loop, which the compiler vectorises as it can.
#include "dempnm/core/types.hpp"

#include <cstddef>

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

/// The two implementations behind it (for tests and benchmarks): the portable loop, and the
/// AVX-512 one where the build has AVX-512 (has_avx512_pair_kernel).
void linear_pair_forces_portable(const PairKernelArgs& args, std::size_t first, std::size_t last);
#if defined(__AVX512F__)
constexpr bool has_avx512_pair_kernel = true;
void linear_pair_forces_avx512(const PairKernelArgs& args, std::size_t first, std::size_t last);
#else
constexpr bool has_avx512_pair_kernel = false;
#endif

} // namespace dempnm::dem
