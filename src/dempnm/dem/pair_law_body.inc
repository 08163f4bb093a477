// The linear contact law of the vector pair kernels (pair_kernel.hpp), written once: included by
// pair_kernel_avx2.cpp and pair_kernel_avx512.cpp inside their target regions and anonymous
// namespaces, so that each compiles it for its own instruction set, with its own vector types.
// Not a header: it has no include guard and uses what the including file defines first:
//  - a group type Group with the vector type Group::T and the lane mask Group::M;
//  - Access<Group>(count): its lanes (`live`) and its loads and stores (radii,
//    records, consecutive3, get1, get1_where, put1, put3);
//  - on T: broadcast(x, T), add, sub, mul, fma (a b + c), fnma (c − a b), fms (a b − c), rsqrt,
//    minimum; on masks: lt(m, a, b) and gt(m, a, b) (m and a < b, m and a > b), either, none,
//    blend(m, no, yes), zero_unless(m, x), rescale(m, f, x, y, z) ((x, y, z) ← f (x, y, z) in the
//    lanes of m, unchanged in the others);
//  - the two rescales of the spring: turned_scale(turn, |s|², |s_t|², |s|² − |s_t|², 1), the
//    factor √(|s|²/|s_t|²) that turns the spring into the tangent plane keeping its magnitude,
//    and slip_scale(slide, μ Fn, |F_s|², 1), the factor μ Fn/|F_s| that caps a sliding one.
// Every lane does the same arithmetic whatever the group: a branch is taken when a lane of the
// group needs it, and its masks leave the other lanes as they were.

template <class T> inline T dot3(T ax, T ay, T az, T bx, T by, T bz) {
    return fma(ax, bx, fma(ay, by, mul(az, bz)));
}

/// The law for the pairs [k, k + count) of a group; with Cap the capillary attraction of
/// capillary_law.hpp is added.
template <class Group, bool Cap>
inline void law(const PairKernelArgs& g, std::size_t k, std::size_t count) {
    using T = typename Group::T;
    using M = typename Group::M;
    const Access<Group> mem(count);
    const T ra = mem.radii(g.radius, g.i + k), rb = mem.radii(g.radius, g.j + k);
    const auto pa = mem.records(g.position, g.i + k);
    const auto pb = mem.records(g.position, g.j + k);
    const T dx = sub(pb.x, pa.x), dy = sub(pb.y, pa.y), dz = sub(pb.z, pa.z);
    const T rs = add(ra, rb);
    const T d2 = dot3(dx, dy, dz, dx, dy, dz);
    const M touch = lt(mem.live, d2, mul(rs, rs));
    // near ⊇ touch: within the capillary range (surface gap < gap_fraction · r_min).
    M near = touch;
    if constexpr (Cap) {
        const T reach = fma(broadcast(g.capillary_gap_fraction, T{}), minimum(ra, rb), rs);
        near = either(lt(mem.live, d2, mul(reach, reach)), touch);
    }
    double* shear = g.shear + 3 * k;
    if (none(near)) { // no contact (nor attraction) in the group: all zero
        const T zero = broadcast(0.0, T{});
        mem.put3(shear, zero, zero, zero);
        mem.put3(g.force + 3 * k, zero, zero, zero);
        mem.put3(g.moment_arm + 3 * k, zero, zero, zero);
        mem.put1(g.overlap + k, zero);
        if constexpr (Cap)
            mem.put1(g.capillary + k, zero);
        return;
    }
    const T one = broadcast(1.0, T{});
    const T inv = rsqrt(blend(near, one, d2));
    const T nx = mul(dx, inv), ny = mul(dy, inv), nz = mul(dz, inv);
    const T overlap = sub(rs, mul(d2, inv));
    const T kn = mem.get1(g.normal_stiffness + k);
    // Relative velocity of the contact point: v_b − v_a − (r_a ω_a + r_b ω_b) × n.
    const auto va = mem.records(g.velocity, g.i + k);
    const auto vb = mem.records(g.velocity, g.j + k);
    const auto oa = mem.records(g.angular_velocity, g.i + k);
    const auto ob = mem.records(g.angular_velocity, g.j + k);
    const T wx = fma(ra, oa.x, mul(rb, ob.x));
    const T wy = fma(ra, oa.y, mul(rb, ob.y));
    const T wz = fma(ra, oa.z, mul(rb, ob.z));
    const T vx = sub(sub(vb.x, va.x), fms(wy, nz, mul(wz, ny)));
    const T vy = sub(sub(vb.y, va.y), fms(wz, nx, mul(wx, nz)));
    const T vz = sub(sub(vb.z, va.z), fms(wx, ny, mul(wy, nx)));
    // Rotate the stored spring into the tangent plane, keeping its magnitude (turned_scale), or not
    // at all when the change is within rounding.
    const auto s0 = mem.consecutive3(shear);
    const T sn = dot3(s0.x, s0.y, s0.z, nx, ny, nz);
    T sx = fnma(sn, nx, s0.x), sy = fnma(sn, ny, s0.y), sz = fnma(sn, nz, s0.z);
    const T old2 = dot3(s0.x, s0.y, s0.z, s0.x, s0.y, s0.z);
    const T new2 = dot3(sx, sy, sz, sx, sy, sz);
    const T lost = sub(old2, new2);
    const M turn = gt(gt(touch, new2, broadcast(0.0, T{})), lost, mul(broadcast(1e-15, T{}), old2));
    if (!none(turn)) {
        const T keep = turned_scale(turn, old2, new2, lost, one);
        rescale(turn, keep, sx, sy, sz);
    }
    // Increment by ks·v_t·dt, then cap at μ·Fn (Coulomb).
    const T vn = dot3(vx, vy, vz, nx, ny, nz);
    const T ksh = mul(kn, broadcast(g.shear_ratio * g.dt, T{}));
    sx = fma(ksh, fnma(vn, nx, vx), sx);
    sy = fma(ksh, fnma(vn, ny, vy), sy);
    sz = fma(ksh, fnma(vn, nz, vz), sz);
    const T fn = mul(kn, overlap);
    const T cap = mul(broadcast(g.friction, T{}), fn);
    const T fs2 = dot3(sx, sy, sz, sx, sy, sz);
    const M slide = gt(touch, fs2, mul(cap, cap));
    if (!none(slide)) {
        const T slip = slip_scale(slide, cap, fs2, one);
        rescale(slide, slip, sx, sy, sz);
    }
    sx = zero_unless(touch, sx);
    sy = zero_unless(touch, sy);
    sz = zero_unless(touch, sz);
    mem.put3(shear, sx, sy, sz);
    T fx = zero_unless(touch, fnma(fn, nx, sx));
    T fy = zero_unless(touch, fnma(fn, ny, sy));
    T fz = zero_unless(touch, fnma(fn, nz, sz));
    if constexpr (Cap) { // + F_cap n on i, towards j
        const T att = mem.get1_where(near, g.capillary_base + k);
        fx = fma(att, nx, fx);
        fy = fma(att, ny, fy);
        fz = fma(att, nz, fz);
        mem.put1(g.capillary + k, att);
    }
    mem.put3(g.force + 3 * k, fx, fy, fz);
    mem.put3(g.moment_arm + 3 * k, zero_unless(touch, fms(ny, sz, mul(nz, sy))),
             zero_unless(touch, fms(nz, sx, mul(nx, sz))),
             zero_unless(touch, fms(nx, sy, mul(ny, sx))));
    mem.put1(g.overlap + k, zero_unless(touch, overlap));
}
