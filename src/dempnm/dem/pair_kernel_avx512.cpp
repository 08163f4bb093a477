// The AVX-512 pair kernel (pair_kernel.hpp): a group of 8 pairs is one 8-lane vector. Compiled for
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
inline V dot(V ax, V ay, V az, V bx, V by, V bz) {
    return fma(ax, bx, fma(ay, by, mul(az, bz)));
}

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

/// The groups of [first, last); with Cap the capillary attraction of capillary_law.hpp is added.
template <bool Cap>
void avx512_groups(const PairKernelArgs& g, std::size_t first, std::size_t last) {
    const V mu = splat(g.friction);
    const V gap = splat(g.capillary_gap_fraction);
    const V ks_dt = splat(g.shear_ratio * g.dt);
    for (std::size_t k = first; k < last; k += pair_group) {
        const std::size_t live_count = last - k < pair_group ? last - k : pair_group; // no std::min
        const auto live = static_cast<__mmask8>((1u << live_count) - 1u);
        const auto live3 = static_cast<__mmask32>((1u << (3 * live_count)) - 1u);
        if (k + partner_prefetch_distance + pair_group <= last)
            prefetch_partners(g, k + partner_prefetch_distance, pair_group);
        const __m256i ia = _mm256_maskz_loadu_epi32(live, g.i + k);
        const __m256i ib = _mm256_maskz_loadu_epi32(live, g.j + k);
        const V ra = gather(g.radius, ia, live), rb = gather(g.radius, ib, live);
        const Split3 pa = load_records(g.position, g.i + k, live_count);
        const Split3 pb = load_records(g.position, g.j + k, live_count);
        const V dx = sub(pb.x, pa.x), dy = sub(pb.y, pa.y), dz = sub(pb.z, pa.z);
        const V rs = add(ra, rb);
        const V d2 = dot(dx, dy, dz, dx, dy, dz);
        const __mmask8 touch = _mm512_mask_cmp_pd_mask(live, d2, mul(rs, rs), _CMP_LT_OQ);
        // near ⊇ touch: within the capillary range (surface gap < gap_fraction · r_min).
        __mmask8 near = touch;
        if constexpr (Cap) {
            // (the masked form with an explicit source: see load_records)
            const V rmin = _mm512_mask_min_pd(_mm512_setzero_pd(), 0xFF, ra, rb);
            const V reach = fma(gap, rmin, rs);
            near = _mm512_mask_cmp_pd_mask(live, d2, mul(reach, reach), _CMP_LT_OQ) | touch;
        }
        double* shear = g.shear + 3 * k;
        if (near == 0) { // no contact (nor attraction) in the group: all zero
            const V zero = _mm512_setzero_pd();
            store3(shear, live3, zero, zero, zero);
            store3(g.force + 3 * k, live3, zero, zero, zero);
            store3(g.moment_arm + 3 * k, live3, zero, zero, zero);
            _mm512_mask_storeu_pd(g.overlap + k, live, zero);
            if constexpr (Cap)
                _mm512_mask_storeu_pd(g.capillary + k, live, zero);
            continue;
        }
        const V inv = rsqrt(_mm512_mask_blend_pd(near, splat(1.0), d2));
        const V nx = mul(dx, inv), ny = mul(dy, inv), nz = mul(dz, inv);
        const V overlap = sub(rs, mul(d2, inv));
        const V kn = _mm512_maskz_loadu_pd(live, g.normal_stiffness + k);
        // Relative velocity of the contact point: v_b − v_a − (r_a ω_a + r_b ω_b) × n.
        const Split3 va = load_records(g.velocity, g.i + k, live_count);
        const Split3 vb = load_records(g.velocity, g.j + k, live_count);
        const Split3 oa = load_records(g.angular_velocity, g.i + k, live_count);
        const Split3 ob = load_records(g.angular_velocity, g.j + k, live_count);
        const V wx = fma(ra, oa.x, mul(rb, ob.x));
        const V wy = fma(ra, oa.y, mul(rb, ob.y));
        const V wz = fma(ra, oa.z, mul(rb, ob.z));
        const V vx = sub(sub(vb.x, va.x), _mm512_fmsub_pd(wy, nz, mul(wz, ny)));
        const V vy = sub(sub(vb.y, va.y), _mm512_fmsub_pd(wz, nx, mul(wx, nz)));
        const V vz = sub(sub(vb.z, va.z), _mm512_fmsub_pd(wx, ny, mul(wy, nx)));
        // Rotate the stored spring into the tangent plane, keeping its magnitude:
        // √(|s|²/|s_t|²) = √(1 + ρ), ρ = (|s|² − |s_t|²)/|s_t|², by its series when ρ ≤ 1e-4
        // (truncation 5ρ⁴/128 < 4e-18), exactly otherwise; skipped within rounding.
        const Split3 s0 = load3(shear, live3);
        const V sn = dot(s0.x, s0.y, s0.z, nx, ny, nz);
        V sx = fnma(sn, nx, s0.x), sy = fnma(sn, ny, s0.y), sz = fnma(sn, nz, s0.z);
        const V old2 = dot(s0.x, s0.y, s0.z, s0.x, s0.y, s0.z);
        const V new2 = dot(sx, sy, sz, sx, sy, sz);
        const V lost = sub(old2, new2);
        const __mmask8 turn = _mm512_mask_cmp_pd_mask(
            _mm512_mask_cmp_pd_mask(touch, new2, _mm512_setzero_pd(), _CMP_GT_OQ), lost,
            mul(splat(1e-15), old2), _CMP_GT_OQ);
        if (turn != 0) {
            const V rho = mul(lost, recip(_mm512_mask_blend_pd(turn, splat(1.0), new2)));
            V keep =
                fma(rho, fma(rho, fma(rho, splat(0.0625), splat(-0.125)), splat(0.5)), splat(1.0));
            const __mmask8 large = _mm512_mask_cmp_pd_mask(turn, rho, splat(1e-4), _CMP_GT_OQ);
            if (large != 0)
                keep =
                    _mm512_mask_sqrt_pd(keep, large, _mm512_mask_div_pd(keep, large, old2, new2));
            sx = _mm512_mask_mul_pd(sx, turn, sx, keep);
            sy = _mm512_mask_mul_pd(sy, turn, sy, keep);
            sz = _mm512_mask_mul_pd(sz, turn, sz, keep);
        }
        // Increment by ks·v_t·dt, then cap at μ·Fn (Coulomb).
        const V vn = dot(vx, vy, vz, nx, ny, nz);
        const V ksh = mul(kn, ks_dt);
        sx = fma(ksh, fnma(vn, nx, vx), sx);
        sy = fma(ksh, fnma(vn, ny, vy), sy);
        sz = fma(ksh, fnma(vn, nz, vz), sz);
        const V fn = mul(kn, overlap);
        const V cap = mul(mu, fn);
        const V fs2 = dot(sx, sy, sz, sx, sy, sz);
        const __mmask8 slide = _mm512_mask_cmp_pd_mask(touch, fs2, mul(cap, cap), _CMP_GT_OQ);
        if (slide != 0) {
            const V slip = mul(cap, rsqrt(_mm512_mask_blend_pd(slide, splat(1.0), fs2)));
            sx = _mm512_mask_mul_pd(sx, slide, sx, slip);
            sy = _mm512_mask_mul_pd(sy, slide, sy, slip);
            sz = _mm512_mask_mul_pd(sz, slide, sz, slip);
        }
        sx = _mm512_maskz_mov_pd(touch, sx);
        sy = _mm512_maskz_mov_pd(touch, sy);
        sz = _mm512_maskz_mov_pd(touch, sz);
        store3(shear, live3, sx, sy, sz);
        V fx = _mm512_maskz_mov_pd(touch, fnma(fn, nx, sx));
        V fy = _mm512_maskz_mov_pd(touch, fnma(fn, ny, sy));
        V fz = _mm512_maskz_mov_pd(touch, fnma(fn, nz, sz));
        if constexpr (Cap) { // + F_cap n on i, towards j
            const V att = _mm512_maskz_loadu_pd(near, g.capillary_base + k);
            fx = fma(att, nx, fx);
            fy = fma(att, ny, fy);
            fz = fma(att, nz, fz);
            _mm512_mask_storeu_pd(g.capillary + k, live, att);
        }
        store3(g.force + 3 * k, live3, fx, fy, fz);
        store3(g.moment_arm + 3 * k, live3,
               _mm512_maskz_mov_pd(touch, _mm512_fmsub_pd(ny, sz, mul(nz, sy))),
               _mm512_maskz_mov_pd(touch, _mm512_fmsub_pd(nz, sx, mul(nx, sz))),
               _mm512_maskz_mov_pd(touch, _mm512_fmsub_pd(nx, sy, mul(ny, sx))));
        _mm512_mask_storeu_pd(g.overlap + k, live, _mm512_maskz_mov_pd(touch, overlap));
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
