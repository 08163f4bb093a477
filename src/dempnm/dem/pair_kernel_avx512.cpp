// The AVX-512 pair kernel (pair_kernel.hpp): a group of 8 pairs is one 8-lane vector, and two
// groups are computed side by side (the law of pair_law_body.inc). Compiled for
// AVX-512F/VL by the target pragma below whatever the build's -march, and run only where the CPU
// has it (pair_kernel.cpp checks). Everything defined inside the pragma region is local to this
// file, so no AVX-512 code can be picked by the linker for a function used elsewhere; nor does it
// instantiate a standard-library template (such a copy could be).
#include "dempnm/dem/pair_kernel.hpp"
#include "dempnm/dem/pair_kernel_isa.hpp"

#if DEMPNM_X86_KERNELS
#include <immintrin.h>

#pragma GCC push_options
#pragma GCC target("avx512f,avx512vl,avx2,fma")

namespace dempnm::dem {

namespace {

using V = __m512d;

inline V splat(double x) {
    return _mm512_set1_pd(x);
}
inline V add(V a, V b) {
    return _mm512_add_pd(a, b);
}
inline V sub(V a, V b) {
    return _mm512_sub_pd(a, b);
}
inline V mul(V a, V b) {
    return _mm512_mul_pd(a, b);
}
inline V fma(V a, V b, V c) {
    return _mm512_fmadd_pd(a, b, c);
} // a b + c
inline V fnma(V a, V b, V c) {
    return _mm512_fnmadd_pd(a, b, c);
} // c − a b

/// 1/√x: the 14-bit estimate and two Newton steps y ← y (3/2 − x y²/2) (relative error ~1e-16).
inline V rsqrt(V x) {
    const V half_x = mul(x, splat(0.5));
    V y = _mm512_maskz_rsqrt14_pd(0xFF, x);
    y = mul(y, fnma(half_x, mul(y, y), splat(1.5)));
    y = mul(y, fnma(half_x, mul(y, y), splat(1.5)));
    return y;
}

/// 1/x: the 14-bit estimate and two Newton steps y ← y (2 − x y).
inline V recip(V x) {
    V y = _mm512_maskz_rcp14_pd(0xFF, x);
    y = mul(y, fnma(x, y, splat(2.0)));
    y = mul(y, fnma(x, y, splat(2.0)));
    return y;
}

/// Three interleaved components of 8 consecutive records (x, y, z, x, y, z, ...): load and split.
struct Split3 {
    V x, y, z;
};

inline Split3 load3(const double* p, __mmask32 live3) {
    const V a = _mm512_maskz_loadu_pd(static_cast<__mmask8>(live3), p);
    const V b = _mm512_maskz_loadu_pd(static_cast<__mmask8>(live3 >> 8), p + 8);
    const V c = _mm512_maskz_loadu_pd(static_cast<__mmask8>(live3 >> 16), p + 16);
    const V x1 = _mm512_permutex2var_pd(a, _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0), b);
    const V y1 = _mm512_permutex2var_pd(a, _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0), b);
    const V z1 = _mm512_permutex2var_pd(a, _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0), b);
    return {_mm512_permutex2var_pd(x1, _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13), c),
            _mm512_permutex2var_pd(y1, _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14), c),
            _mm512_permutex2var_pd(z1, _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15), c)};
}

inline void store3(double* p, __mmask32 live3, V x, V y, V z) {
    const V ta = _mm512_permutex2var_pd(x, _mm512_setr_epi64(0, 8, 0, 1, 9, 0, 2, 10), y);
    const V a = _mm512_permutex2var_pd(ta, _mm512_setr_epi64(0, 1, 8, 3, 4, 9, 6, 7), z);
    const V tb = _mm512_permutex2var_pd(x, _mm512_setr_epi64(0, 3, 11, 0, 4, 12, 0, 5), y);
    const V b = _mm512_permutex2var_pd(tb, _mm512_setr_epi64(10, 1, 2, 11, 4, 5, 12, 7), z);
    const V tc = _mm512_permutex2var_pd(y, _mm512_setr_epi64(5, 13, 0, 6, 14, 0, 7, 15), z);
    const V c = _mm512_permutex2var_pd(tc, _mm512_setr_epi64(0, 1, 14, 3, 4, 15, 6, 7), x);
    _mm512_mask_storeu_pd(p, static_cast<__mmask8>(live3), a);
    _mm512_mask_storeu_pd(p + 8, static_cast<__mmask8>(live3 >> 8), b);
    _mm512_mask_storeu_pd(p + 16, static_cast<__mmask8>(live3 >> 16), c);
}

/// (x, y, z) of the records base + 3 index[l] for the 8 lanes l (lanes past `count` read record 0):
/// eight 3-wide loads and an 8 × 4 transpose, much cheaper than three gathers.
inline Split3 load_records(const double* base, const Index* index, std::size_t count) {
    auto at = [&](std::size_t l) {
        const std::size_t r = l < count ? 3 * static_cast<std::size_t>(index[l]) : 0;
        return _mm256_maskz_loadu_pd(0x7, base + r);
    };
    // The all-ones-mask forms with an explicit (zero) source: the plain intrinsics of GCC 12 pass
    // an undefined vector that -Wmaybe-uninitialized reports.
    const V zero = _mm512_setzero_pd();
    auto pair_of = [&](std::size_t l) { // records l, l + 1 in one vector: x y z . x y z .
        const V low = _mm512_mask_insertf64x4(zero, 0xFF, zero, at(l), 0);
        return _mm512_mask_insertf64x4(zero, 0xFF, low, at(l + 1), 1);
    };
    const V z0 = pair_of(0), z1 = pair_of(2), z2 = pair_of(4), z3 = pair_of(6);
    const V lo01 = _mm512_mask_unpacklo_pd(zero, 0xFF, z0, z1); // x0 x2 z0 z2 x1 x3 z1 z3
    const V hi01 = _mm512_mask_unpackhi_pd(zero, 0xFF, z0, z1); // y0 y2 . . y1 y3 . .
    const V lo23 = _mm512_mask_unpacklo_pd(zero, 0xFF, z2, z3);
    const V hi23 = _mm512_mask_unpackhi_pd(zero, 0xFF, z2, z3);
    const __m512i xs = _mm512_setr_epi64(0, 4, 1, 5, 8, 12, 9, 13);
    const __m512i zs = _mm512_setr_epi64(2, 6, 3, 7, 10, 14, 11, 15);
    return {_mm512_permutex2var_pd(lo01, xs, lo23), _mm512_permutex2var_pd(hi01, xs, hi23),
            _mm512_permutex2var_pd(lo01, zs, lo23)};
}

inline V gather(const double* base, __m256i index, __mmask8 live) {
    return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), live, index, base, 8);
}

// The law is written once (`law` below) for two group types: One, a group of 8 pairs (one
// vector, possibly partial), and Two, two full groups side by side (16 pairs), every operation on
// both. The two groups' dependency chains (the reciprocal square roots, the spring's rotation and
// cap) are independent, and the core overlaps them. Lane by lane the arithmetic is a single
// group's, so the results are bit for bit the same: a branch is taken when a lane of either group
// needs it, and its masks leave the other lanes as they were.
using Mask = __mmask8;
inline V broadcast(double x, V) {
    return splat(x);
}
inline V fms(V a, V b, V c) { // a b − c
    return _mm512_fmsub_pd(a, b, c);
}
inline Mask lt(Mask m, V a, V b) { // m and a < b
    return _mm512_mask_cmp_pd_mask(m, a, b, _CMP_LT_OQ);
}
inline Mask gt(Mask m, V a, V b) { // m and a > b
    return _mm512_mask_cmp_pd_mask(m, a, b, _CMP_GT_OQ);
}
inline V blend(Mask m, V no, V yes) { // m ? yes : no
    return _mm512_mask_blend_pd(m, no, yes);
}
inline V zero_unless(Mask m, V x) {
    return _mm512_maskz_mov_pd(m, x);
}
inline V mul_where(V src, Mask m, V a, V b) { // m ? a b : src
    return _mm512_mask_mul_pd(src, m, a, b);
}
inline V sqrt_where(V src, Mask m, V a) {
    return _mm512_mask_sqrt_pd(src, m, a);
}
inline V div_where(V src, Mask m, V a, V b) {
    return _mm512_mask_div_pd(src, m, a, b);
}
inline V minimum(V a, V b) { // (the masked form with an explicit source: see load_records)
    return _mm512_mask_min_pd(_mm512_setzero_pd(), 0xFF, a, b);
}
inline Mask either(Mask a, Mask b) {
    return static_cast<Mask>(a | b);
}
inline bool none(Mask m) {
    return m == 0;
}

struct V2 {
    V a, b;
};
struct Mask2 {
    Mask a, b;
};
inline V2 broadcast(double x, V2) {
    return {splat(x), splat(x)};
}
#define DEMPNM_ON_BOTH(R, op, params, args_a, args_b)                                              \
    inline R op params {                                                                           \
        return {op args_a, op args_b};                                                             \
    }
DEMPNM_ON_BOTH(V2, add, (V2 x, V2 y), (x.a, y.a), (x.b, y.b))
DEMPNM_ON_BOTH(V2, sub, (V2 x, V2 y), (x.a, y.a), (x.b, y.b))
DEMPNM_ON_BOTH(V2, mul, (V2 x, V2 y), (x.a, y.a), (x.b, y.b))
DEMPNM_ON_BOTH(V2, fma, (V2 x, V2 y, V2 z), (x.a, y.a, z.a), (x.b, y.b, z.b))
DEMPNM_ON_BOTH(V2, fnma, (V2 x, V2 y, V2 z), (x.a, y.a, z.a), (x.b, y.b, z.b))
DEMPNM_ON_BOTH(V2, fms, (V2 x, V2 y, V2 z), (x.a, y.a, z.a), (x.b, y.b, z.b))
DEMPNM_ON_BOTH(V2, rsqrt, (V2 x), (x.a), (x.b))
DEMPNM_ON_BOTH(V2, recip, (V2 x), (x.a), (x.b))
DEMPNM_ON_BOTH(V2, minimum, (V2 x, V2 y), (x.a, y.a), (x.b, y.b))
DEMPNM_ON_BOTH(Mask2, lt, (Mask2 m, V2 x, V2 y), (m.a, x.a, y.a), (m.b, x.b, y.b))
DEMPNM_ON_BOTH(Mask2, gt, (Mask2 m, V2 x, V2 y), (m.a, x.a, y.a), (m.b, x.b, y.b))
DEMPNM_ON_BOTH(V2, blend, (Mask2 m, V2 x, V2 y), (m.a, x.a, y.a), (m.b, x.b, y.b))
DEMPNM_ON_BOTH(V2, zero_unless, (Mask2 m, V2 x), (m.a, x.a), (m.b, x.b))
DEMPNM_ON_BOTH(V2, mul_where, (V2 s, Mask2 m, V2 x, V2 y), (s.a, m.a, x.a, y.a),
               (s.b, m.b, x.b, y.b))
DEMPNM_ON_BOTH(V2, sqrt_where, (V2 s, Mask2 m, V2 x), (s.a, m.a, x.a), (s.b, m.b, x.b))
DEMPNM_ON_BOTH(V2, div_where, (V2 s, Mask2 m, V2 x, V2 y), (s.a, m.a, x.a, y.a),
               (s.b, m.b, x.b, y.b))
DEMPNM_ON_BOTH(Mask2, either, (Mask2 x, Mask2 y), (x.a, y.a), (x.b, y.b))
#undef DEMPNM_ON_BOTH
inline bool none(Mask2 m) {
    return (m.a | m.b) == 0;
}
struct Split3x2 {
    V2 x, y, z;
};

/// The memory side of a group: its lanes, and the per-pair and per-particle reads and writes.
struct One {
    using T = V;
    using M = Mask;
};
struct Two {
    using T = V2;
    using M = Mask2;
};
template <class Group> struct Access;

template <> struct Access<One> {
    explicit Access(std::size_t count_)
        : count(count_), live(static_cast<Mask>((1u << count_) - 1u)),
          live3(static_cast<__mmask32>((1u << (3 * count_)) - 1u)) {}
    std::size_t count;
    Mask live;
    __mmask32 live3;
    V radii(const double* r, const Index* index) const {
        return gather(r, _mm256_maskz_loadu_epi32(live, index), live);
    }
    Split3 records(const double* base, const Index* index) const {
        return load_records(base, index, count);
    }
    Split3 consecutive3(const double* p) const { return load3(p, live3); }
    void put3(double* p, V x, V y, V z) const { store3(p, live3, x, y, z); }
    V get1(const double* p) const { return _mm512_maskz_loadu_pd(live, p); }
    V get1_where(Mask m, const double* p) const { return _mm512_maskz_loadu_pd(m, p); }
    void put1(double* p, V x) const { _mm512_mask_storeu_pd(p, live, x); }
};

template <> struct Access<Two> {
    explicit Access(std::size_t) : first(pair_group), second(pair_group) {}
    Access<One> first, second;
    Mask2 live{0xFF, 0xFF};
    V2 radii(const double* r, const Index* index) const {
        return {first.radii(r, index), second.radii(r, index + pair_group)};
    }
    Split3x2 records(const double* base, const Index* index) const {
        return join(first.records(base, index), second.records(base, index + pair_group));
    }
    Split3x2 consecutive3(const double* p) const {
        return join(first.consecutive3(p), second.consecutive3(p + 3 * pair_group));
    }
    void put3(double* p, V2 x, V2 y, V2 z) const {
        first.put3(p, x.a, y.a, z.a);
        second.put3(p + 3 * pair_group, x.b, y.b, z.b);
    }
    V2 get1(const double* p) const { return {first.get1(p), second.get1(p + pair_group)}; }
    V2 get1_where(Mask2 m, const double* p) const {
        return {first.get1_where(m.a, p), second.get1_where(m.b, p + pair_group)};
    }
    void put1(double* p, V2 x) const {
        first.put1(p, x.a);
        second.put1(p + pair_group, x.b);
    }
    static Split3x2 join(const Split3& a, const Split3& b) {
        return {{a.x, b.x}, {a.y, b.y}, {a.z, b.z}};
    }
};

/// √(|s|²/|s_t|²) = √(1 + ρ), ρ = (|s|² − |s_t|²)/|s_t|², for the turned lanes: by its series
/// when ρ ≤ 1e-4 (truncation 5ρ⁴/128 < 4e-18), exactly otherwise.
template <class T, class M> inline T turned_scale(M turn, T old2, T new2, T lost, T one) {
    const T rho = mul(lost, recip(blend(turn, one, new2)));
    T keep =
        fma(rho,
            fma(rho, fma(rho, broadcast(0.0625, T{}), broadcast(-0.125, T{})), broadcast(0.5, T{})),
            one);
    const M large = gt(turn, rho, broadcast(1e-4, T{}));
    if (!none(large))
        keep = sqrt_where(keep, large, div_where(keep, large, old2, new2));
    return keep;
}

/// μ Fn/|F_s| for the sliding lanes, by the refined reciprocal square root.
template <class T, class M> inline T slip_scale(M slide, T cap, T fs2, T one) {
    return mul(cap, rsqrt(blend(slide, one, fs2)));
}

/// (x, y, z) ← f (x, y, z) in the lanes of m (masked products).
template <class T, class M> inline void rescale(M m, T f, T& x, T& y, T& z) {
    x = mul_where(x, m, x, f);
    y = mul_where(y, m, y, f);
    z = mul_where(z, m, z, f);
}

#include "dempnm/dem/pair_law_body.inc"

/// The groups of [first, last), two at a time while two are left.
template <bool Cap>
void avx512_groups(const PairKernelArgs& g, std::size_t first, std::size_t last) {
    std::size_t k = first;
    for (; k + 2 * pair_group <= last; k += 2 * pair_group) {
        if (k + partner_prefetch_distance + 2 * pair_group <= last)
            prefetch_partners(g, k + partner_prefetch_distance, 2 * pair_group);
        law<Two, Cap>(g, k, 2 * pair_group);
    }
    for (; k < last; k += pair_group) {
        const std::size_t count = last - k < pair_group ? last - k : pair_group; // no std::min
        if (k + partner_prefetch_distance + pair_group <= last)
            prefetch_partners(g, k + partner_prefetch_distance, pair_group);
        law<One, Cap>(g, k, count);
    }
}

} // namespace

void linear_pair_forces_avx512(const PairKernelArgs& g, std::size_t first, std::size_t last) {
    if (g.capillary_base != nullptr)
        avx512_groups<true>(g, first, last);
    else
        avx512_groups<false>(g, first, last);
}

} // namespace dempnm::dem

#pragma GCC pop_options

#else

namespace dempnm::dem {
void linear_pair_forces_avx512(const PairKernelArgs&, std::size_t, std::size_t) {
    throw_kernel_not_built("avx512");
}
} // namespace dempnm::dem

#endif
