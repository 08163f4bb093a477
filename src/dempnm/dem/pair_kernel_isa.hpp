#pragma once
// Which x86-64 vector kernels this build holds, and whether this CPU runs them (pair_kernel.hpp).
// Only GCC and clang on x86-64 compile the vector kernels (target pragmas, __builtin_cpu_supports);
// elsewhere the portable loop is the only kernel.
#include "dempnm/dem/pair_kernel.hpp"

#include <cstddef>
#include <string>

#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
#define DEMPNM_X86_KERNELS 1
#else
#define DEMPNM_X86_KERNELS 0
#endif

namespace dempnm::dem {

/// AVX2 and FMA (the avx2 kernel).
inline bool cpu_runs_avx2_kernel() {
#if DEMPNM_X86_KERNELS
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
    return false;
#endif
}

/// AVX-512F and VL (the avx512 kernel, which also uses AVX2 and FMA).
inline bool cpu_runs_avx512_kernel() {
#if DEMPNM_X86_KERNELS
    return cpu_runs_avx2_kernel() && __builtin_cpu_supports("avx512f") &&
           __builtin_cpu_supports("avx512vl");
#else
    return false;
#endif
}

/// How many pairs ahead of the group they compute the kernels prefetch the second particles.
constexpr std::size_t partner_prefetch_distance = 32;

/// Asks for the position, velocity and spin records of the second particles of the pairs
/// [k, k + count) (a hint: no fault, no result). The first particles of consecutive pairs are a
/// few particles in ascending order, which the hardware prefetcher follows; the second ones are
/// scattered, and on two threads some were just written by the other core, so their loads
/// otherwise stall the group (issue 18: the contact phase 9 % shorter on 2 threads).
/// Defined outside the kernels' target regions, so it is plain x86-64 code wherever it is used.
inline void prefetch_partners(const PairKernelArgs& g, std::size_t k, std::size_t count) {
    for (std::size_t l = 0; l < count; ++l) {
        const std::size_t r = 3 * static_cast<std::size_t>(g.j[k + l]);
        __builtin_prefetch(g.position + r);
        __builtin_prefetch(g.velocity + r);
        __builtin_prefetch(g.angular_velocity + r);
    }
}

/// The body of a kernel this build does not hold (never called: pair_kernel_function refuses it).
[[noreturn]] void throw_kernel_not_built(const std::string& name);

} // namespace dempnm::dem
