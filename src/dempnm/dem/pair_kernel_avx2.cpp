// The AVX2 + FMA pair kernel (pair_kernel.hpp): a group of 8 pairs is two 4-lane vectors. Compiled
// for AVX2 and FMA by the target pragma below whatever the build's -march, and run only where the
// CPU has them (pair_kernel.cpp checks). Everything defined inside the pragma region is local to
// this file, so no AVX2 code can be picked by the linker for a function used elsewhere; nor does
// it instantiate a standard-library template (such a copy could be).
//
// Every lane does the same arithmetic, and the lanes past the pair count are masked, so a pair's
// result does not depend on where it falls. AVX2 has no double-precision reciprocal square root:
// 1/|d| comes from the single-precision estimate refined by Newton steps (rsqrt below); the rare
// spring rescales (a turned or sliding spring) take exact square roots and divisions. Full groups
// read and write the per-pair arrays with full-width loads and stores (masked stores are
// microcoded on AMD cores), only the last, partial quad with masked ones.
#include "dempnm/dem/pair_kernel.hpp"
#include "dempnm/dem/pair_kernel_isa.hpp"

#if DEMPNM_X86_KERNELS
#include <immintrin.h>

#pragma GCC push_options
#pragma GCC target("avx2,fma")

namespace dempnm::dem {
namespace {

using V = __m256d;
using M = __m256d; ///< a lane mask: all bits set (true) or clear (false)

inline V splat(double x) {
    return _mm256_set1_pd(x);
}
inline V add(V a, V b) {
    return _mm256_add_pd(a, b);
}
inline V sub(V a, V b) {
    return _mm256_sub_pd(a, b);
}
inline V mul(V a, V b) {
    return _mm256_mul_pd(a, b);
}
inline V fma(V a, V b, V c) { // a b + c
    return _mm256_fmadd_pd(a, b, c);
}
inline V fnma(V a, V b, V c) { // c − a b
    return _mm256_fnmadd_pd(a, b, c);
}
inline V fms(V a, V b, V c) { // a b − c
    return _mm256_fmsub_pd(a, b, c);
}

inline M less(V a, V b) {
    return _mm256_cmp_pd(a, b, _CMP_LT_OQ);
}
inline M greater(V a, V b) {
    return _mm256_cmp_pd(a, b, _CMP_GT_OQ);
}
inline M both(M a, M b) {
    return _mm256_and_pd(a, b);
}
inline M either(M a, M b) {
    return _mm256_or_pd(a, b);
}
inline bool none(M m) {
    return _mm256_movemask_pd(m) == 0;
}
inline V select(M m, V yes, V no) { // m ? yes : no
    return _mm256_blendv_pd(no, yes, m);
}
inline V keep_if(M m, V x) { // m ? x : 0
    return _mm256_and_pd(m, x);
}

/// 1/√x for x in the range of a float (1e-38 .. 1e38; squared distances between grains): the 12-bit
/// single-precision estimate and three Newton steps y ← y (3/2 − x y²/2) (relative error ~1e-16),
/// without the divider, which the square root and division of the exact form keep busy for about
/// 20 cycles a group of 4.
inline V rsqrt(V x) {
    const V half_x = mul(x, splat(0.5));
    V y = _mm256_cvtps_pd(_mm_rsqrt_ps(_mm256_cvtpd_ps(x)));
    y = mul(y, fnma(half_x, mul(y, y), splat(1.5)));
    y = mul(y, fnma(half_x, mul(y, y), splat(1.5)));
    y = mul(y, fnma(half_x, mul(y, y), splat(1.5)));
    return y;
}

/// The lanes [0, count) of a 4-lane vector, as a mask.
inline __m256i live_lanes(std::size_t count) {
    return _mm256_cmpgt_epi64(_mm256_set1_epi64x(static_cast<long long>(count)),
                              _mm256_setr_epi64x(0, 1, 2, 3));
}

struct Split3 {
    V x, y, z;
};

/// Four 3-double records, each loaded into (x, y, z, 0), transposed into x, y, z vectors.
inline Split3 transpose(V r0, V r1, V r2, V r3) {
    const V t0 = _mm256_unpacklo_pd(r0, r1); // x0 x1 z0 z1
    const V t1 = _mm256_unpackhi_pd(r0, r1); // y0 y1 .  .
    const V t2 = _mm256_unpacklo_pd(r2, r3); // x2 x3 z2 z3
    const V t3 = _mm256_unpackhi_pd(r2, r3); // y2 y3 .  .
    return {_mm256_permute2f128_pd(t0, t2, 0x20), _mm256_permute2f128_pd(t1, t3, 0x20),
            _mm256_permute2f128_pd(t0, t2, 0x31)};
}

/// Lanes x, y, z of a record (a function, not a constant: a namespace-scope vector would be built
/// by a static initialiser compiled for AVX2, run on every CPU).
inline __m256i xyz_mask() {
    return _mm256_setr_epi64x(-1, -1, -1, 0);
}

/// (x, y, z) of the records base + 3 index[l] for the 4 lanes l (lanes past `count`: zero).
inline Split3 load_records(const double* base, const Index* index, std::size_t count) {
    auto at = [&](std::size_t l) {
        return l < count
                   ? _mm256_maskload_pd(base + 3 * static_cast<std::size_t>(index[l]), xyz_mask())
                   : _mm256_setzero_pd();
    };
    return transpose(at(0), at(1), at(2), at(3));
}

/// (x, y, z) of the consecutive records p, p + 3, ... (lanes past `count`: zero).
inline Split3 load3(const double* p, std::size_t count) {
    auto at = [&](std::size_t l) {
        return l < count ? _mm256_maskload_pd(p + 3 * l, xyz_mask()) : _mm256_setzero_pd();
    };
    return transpose(at(0), at(1), at(2), at(3));
}

/// Stores x, y, z of the lanes [0, count) as consecutive records p, p + 3, ...
inline void store3(double* p, std::size_t count, V x, V y, V z) {
    const V zero = _mm256_setzero_pd();
    const V t0 = _mm256_unpacklo_pd(x, y);    // x0 y0 x2 y2
    const V t1 = _mm256_unpackhi_pd(x, y);    // x1 y1 x3 y3
    const V t2 = _mm256_unpacklo_pd(z, zero); // z0 0 z2 0
    const V t3 = _mm256_unpackhi_pd(z, zero); // z1 0 z3 0
    const V rows[4] = {_mm256_permute2f128_pd(t0, t2, 0x20), _mm256_permute2f128_pd(t1, t3, 0x20),
                       _mm256_permute2f128_pd(t0, t2, 0x31), _mm256_permute2f128_pd(t1, t3, 0x31)};
    for (std::size_t l = 0; l < count; ++l)
        _mm256_maskstore_pd(p + 3 * l, xyz_mask(), rows[l]);
}

/// (x, y, z) of the 4 consecutive records p .. p + 11: three full loads and blends (no masked
/// memory access, which is slow on some AMD cores).
inline Split3 load3_full(const double* p) {
    const V a = _mm256_loadu_pd(p), b = _mm256_loadu_pd(p + 4), c = _mm256_loadu_pd(p + 8);
    // a = x0 y0 z0 x1, b = y1 z1 x2 y2, c = z2 x3 y3 z3
    const V x = _mm256_blend_pd(_mm256_blend_pd(a, b, 0b0100), c, 0b0010); // x0 x3 x2 x1 (c1)
    const V y = _mm256_blend_pd(_mm256_blend_pd(a, b, 0b1001), c, 0b0100); // b0 y0 c2 b3
    const V z = _mm256_blend_pd(_mm256_blend_pd(a, b, 0b0010), c, 0b1001); // c0 b1 z0 c3
    return {_mm256_permute4x64_pd(x, 0b01101100), _mm256_permute4x64_pd(y, 0b10110001),
            _mm256_permute4x64_pd(z, 0b11000110)};
}

/// Stores x, y, z of 4 lanes as the consecutive records p .. p + 11 (three full stores).
inline void store3_full(double* p, V x, V y, V z) {
    // a = x0 y0 z0 x1, b = y1 z1 x2 y2, c = z2 x3 y3 z3
    const V a = _mm256_blend_pd(_mm256_blend_pd(_mm256_permute4x64_pd(x, 0b01000000),
                                                _mm256_permute4x64_pd(y, 0b00000000), 0b0010),
                                _mm256_permute4x64_pd(z, 0b00000000), 0b0100);
    const V b = _mm256_blend_pd(_mm256_blend_pd(_mm256_permute4x64_pd(x, 0b00100000),
                                                _mm256_permute4x64_pd(y, 0b10000001), 0b1001),
                                _mm256_permute4x64_pd(z, 0b00000100), 0b0010);
    const V c = _mm256_blend_pd(_mm256_blend_pd(_mm256_permute4x64_pd(x, 0b00001100),
                                                _mm256_permute4x64_pd(y, 0b00110000), 0b0100),
                                _mm256_permute4x64_pd(z, 0b11000010), 0b1001);
    _mm256_storeu_pd(p, a);
    _mm256_storeu_pd(p + 4, b);
    _mm256_storeu_pd(p + 8, c);
}

inline V load1(const double* p, __m256i live) {
    return _mm256_maskload_pd(p, live);
}
inline void store1(double* p, __m256i live, V x) {
    _mm256_maskstore_pd(p, live, x);
}

/// r[index[l]] for the 4 lanes: four scalar loads (a hardware gather is slower on AMD cores).
inline V gather4(const double* r, const Index* index) {
    return _mm256_setr_pd(r[index[0]], r[index[1]], r[index[2]], r[index[3]]);
}

/// r[index[l]] for the lanes [0, count) (others: zero).
inline V gather(const double* r, const Index* index, std::size_t count) {
    const __m128i live =
        _mm_cmpgt_epi32(_mm_set1_epi32(static_cast<int>(count)), _mm_setr_epi32(0, 1, 2, 3));
    const __m128i idx = _mm_maskload_epi32(index, live);
    return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), r, idx,
                                    _mm256_castsi256_pd(_mm256_cvtepi32_epi64(live)), 8);
}

inline V broadcast(double x, V) {
    return splat(x);
}
inline V minimum(V a, V b) {
    return _mm256_min_pd(a, b);
}
inline V sqrt_of(V a) {
    return _mm256_sqrt_pd(a);
}
inline V divide(V a, V b) {
    return _mm256_div_pd(a, b);
}

// A full group of 8 pairs as two quads side by side: every operation on both halves. The two
// halves' dependency chains (the reciprocal square root, the spring's rotation and its cap) are
// independent, and the core overlaps them; a quad alone (some 370 instructions, more than the
// reorder window) leaves them waiting. Lane by lane the arithmetic is a quad's, so the results
// are bit for bit those of two quads: a branch below is taken for the group when a lane of either
// half needs it, and its masks leave the other lanes as they were.
struct V2 {
    V lo, hi;
};
inline V2 broadcast(double x, V2) {
    return {splat(x), splat(x)};
}
// Each operation on a V2 is the quad's on both halves.
#define DEMPNM_ON_HALVES_1(op)                                                                     \
    inline V2 op(V2 a) {                                                                           \
        return {op(a.lo), op(a.hi)};                                                               \
    }
#define DEMPNM_ON_HALVES_2(op)                                                                     \
    inline V2 op(V2 a, V2 b) {                                                                     \
        return {op(a.lo, b.lo), op(a.hi, b.hi)};                                                   \
    }
#define DEMPNM_ON_HALVES_3(op)                                                                     \
    inline V2 op(V2 a, V2 b, V2 c) {                                                               \
        return {op(a.lo, b.lo, c.lo), op(a.hi, b.hi, c.hi)};                                       \
    }
DEMPNM_ON_HALVES_2(add)
DEMPNM_ON_HALVES_2(sub)
DEMPNM_ON_HALVES_2(mul)
DEMPNM_ON_HALVES_3(fma)
DEMPNM_ON_HALVES_3(fnma)
DEMPNM_ON_HALVES_3(fms)
DEMPNM_ON_HALVES_2(less)
DEMPNM_ON_HALVES_2(greater)
DEMPNM_ON_HALVES_2(both)
DEMPNM_ON_HALVES_2(either)
DEMPNM_ON_HALVES_3(select)
DEMPNM_ON_HALVES_2(keep_if)
DEMPNM_ON_HALVES_1(rsqrt)
DEMPNM_ON_HALVES_2(minimum)
DEMPNM_ON_HALVES_1(sqrt_of)
DEMPNM_ON_HALVES_2(divide)
#undef DEMPNM_ON_HALVES_1
#undef DEMPNM_ON_HALVES_2
#undef DEMPNM_ON_HALVES_3
inline bool none(V2 m) {
    return none(either(m.lo, m.hi));
}
struct Split3x2 {
    V2 x, y, z;
};

// The masked forms of pair_law_body.inc, for a quad's vector masks and a pair of them.
template <class T> inline T lt(T m, T a, T b) { // m and a < b
    return both(m, less(a, b));
}
template <class T> inline T gt(T m, T a, T b) { // m and a > b
    return both(m, greater(a, b));
}
template <class T> inline T blend(T m, T no, T yes) {
    return select(m, yes, no);
}
template <class T> inline T zero_unless(T m, T x) {
    return keep_if(m, x);
}
/// (x, y, z) ← f (x, y, z) in the lanes of m: a product by f there and by 1 elsewhere, exact.
template <class T> inline void rescale(T m, T f, T& x, T& y, T& z) {
    const T k = select(m, f, broadcast(1.0, T{}));
    x = mul(x, k);
    y = mul(y, k);
    z = mul(z, k);
}

/// √(|s|²/|s_t|²) for the turned lanes, exactly (the divider is fast here; session 14 measured
/// the avx512 kernel's series slower in this kernel).
template <class T> inline T turned_scale(T turn, T old2, T new2, T, T one) {
    return sqrt_of(divide(old2, blend(turn, one, new2)));
}

/// μ Fn/|F_s| for the sliding lanes, exactly.
template <class T> inline T slip_scale(T slide, T cap, T fs2, T one) {
    return divide(cap, sqrt_of(blend(slide, one, fs2)));
}

/// The memory side of a group: its lanes, and the per-pair and per-particle reads and writes.
/// A Quad (4 lanes, T = V) reads and writes the per-pair arrays with full-width loads and stores,
/// a QuadPart (the last, partial one) with masked ones; an Oct is a full group of 8 (T = V2).
struct Quad {
    using T = V;
    using M = V;
};
struct QuadPart {
    using T = V;
    using M = V;
};
struct Oct {
    using T = V2;
    using M = V2;
};
template <class Group> struct Access;

template <bool Full> struct QuadAccess {
    explicit QuadAccess(std::size_t n)
        : count(n), live_i(live_lanes(n)), live(_mm256_castsi256_pd(live_i)) {}
    std::size_t count;
    __m256i live_i;
    M live;
    V radii(const double* r, const Index* index) const {
        return Full ? gather4(r, index) : gather(r, index, count);
    }
    Split3 records(const double* base, const Index* index) const {
        return load_records(base, index, count);
    }
    Split3 consecutive3(const double* p) const { return Full ? load3_full(p) : load3(p, count); }
    void put3(double* p, V x, V y, V z) const {
        if constexpr (Full)
            store3_full(p, x, y, z);
        else
            store3(p, count, x, y, z);
    }
    V get1(const double* p) const {
        if constexpr (Full)
            return _mm256_loadu_pd(p);
        else
            return load1(p, live_i);
    }
    V get1_where(M m, const double* p) const { return keep_if(m, get1(p)); }
    void put1(double* p, V x) const {
        if constexpr (Full)
            _mm256_storeu_pd(p, x);
        else
            store1(p, live_i, x);
    }
};
template <> struct Access<Quad> : QuadAccess<true> { using QuadAccess<true>::QuadAccess; };
template <> struct Access<QuadPart> : QuadAccess<false> { using QuadAccess<false>::QuadAccess; };

template <> struct Access<Oct> {
    explicit Access(std::size_t) : first(4), second(4), live{first.live, second.live} {}
    Access<Quad> first, second;
    V2 live;
    V2 radii(const double* r, const Index* index) const {
        return {first.radii(r, index), second.radii(r, index + 4)};
    }
    Split3x2 records(const double* base, const Index* index) const {
        return join(first.records(base, index), second.records(base, index + 4));
    }
    Split3x2 consecutive3(const double* p) const {
        return join(first.consecutive3(p), second.consecutive3(p + 12));
    }
    void put3(double* p, V2 x, V2 y, V2 z) const {
        first.put3(p, x.lo, y.lo, z.lo);
        second.put3(p + 12, x.hi, y.hi, z.hi);
    }
    V2 get1(const double* p) const { return {first.get1(p), second.get1(p + 4)}; }
    V2 get1_where(V2 m, const double* p) const { return keep_if(m, get1(p)); }
    void put1(double* p, V2 x) const {
        first.put1(p, x.lo);
        second.put1(p + 4, x.hi);
    }
    static Split3x2 join(const Split3& a, const Split3& b) {
        return {{a.x, b.x}, {a.y, b.y}, {a.z, b.z}};
    }
};

#include "dempnm/dem/pair_law_body.inc"

template <bool Cap> void avx2_groups(const PairKernelArgs& g, std::size_t first, std::size_t last) {
    std::size_t k = first;
    for (; k + pair_group <= last; k += pair_group) {
        if (k + partner_prefetch_distance + pair_group <= last)
            prefetch_partners(g, k + partner_prefetch_distance, pair_group);
        law<Oct, Cap>(g, k, pair_group);
    }
    for (; k + 4 <= last; k += 4)
        law<Quad, Cap>(g, k, 4);
    if (k < last)
        law<QuadPart, Cap>(g, k, last - k);
}

} // namespace

void linear_pair_forces_avx2(const PairKernelArgs& g, std::size_t first, std::size_t last) {
    if (g.capillary_base != nullptr)
        avx2_groups<true>(g, first, last);
    else
        avx2_groups<false>(g, first, last);
}

} // namespace dempnm::dem

#pragma GCC pop_options

#else

namespace dempnm::dem {
void linear_pair_forces_avx2(const PairKernelArgs&, std::size_t, std::size_t) {
    throw_kernel_not_built("avx2");
}
} // namespace dempnm::dem

#endif
