#!/usr/bin/env python3
"""Convert a dempnm packing CSV (header x,y,z,r ..., metres) to a LAMMPS data file.

The data file is for `atom_style sphere` (`units si`): one atom type, columns
`atom-ID atom-type diameter density x y z`. The box is the bounding box of the
spheres (sphere surfaces included, as our bench puts its walls there) plus a
margin on each side, so that the six LAMMPS wall planes lie inside the box.

It also measures what in.dem_bench needs, printed as one JSON line on stdout:
  kn_mean      mean of our pair stiffness kn = pi r_min^2 E / (r1 + r2) over the
               touching pairs (|x1 - x2| < r1 + r2) of the packing: the single Kn
               given to LAMMPS gran/hooke/history
  kn_mean_radius  the same law for two spheres of the mean radius (pi r E / 2)
  skin         0.3 x the smallest radius (our default Verlet skin)
  wall_lo/hi   the bounding box of the spheres: where the walls go
Python 3 standard library only.
"""
import argparse
import json
import math
import sys
import time


def read_packing(path):
    """Return lists x, y, z, r from a packing CSV with header x,y,z,r[,extra...]."""
    xs, ys, zs, rs = [], [], [], []
    with open(path, "r", encoding="utf-8") as f:
        header = None
        for line_no, line in enumerate(f, 1):
            s = line.strip()
            if not s:
                continue
            cells = [c.strip() for c in s.split(",")]
            if header is None:
                header = cells
                if header[:4] != ["x", "y", "z", "r"]:
                    sys.exit(f"{path}:{line_no}: header is '{s}', expected it to start with 'x,y,z,r'")
                continue
            if len(cells) != len(header):
                sys.exit(f"{path}:{line_no}: found {len(cells)} values, expected {len(header)}")
            try:
                x, y, z, r = (float(c) for c in cells[:4])
            except ValueError:
                sys.exit(f"{path}:{line_no}: expected numbers, found '{s}'")
            if not (r > 0.0 and all(math.isfinite(v) for v in (x, y, z, r))):
                sys.exit(f"{path}:{line_no}: invalid sphere '{s}'")
            xs.append(x)
            ys.append(y)
            zs.append(z)
            rs.append(r)
    if not rs:
        sys.exit(f"{path}: no spheres")
    return xs, ys, zs, rs


def touching_pairs(xs, ys, zs, rs):
    """Yield (i, j) with i < j and |xi - xj| < ri + rj, using a uniform cell grid
    of cell size 2 r_max (so touching pairs are in the same or adjacent cells)."""
    n = len(rs)
    h = 2.0 * max(rs)
    x0, y0, z0 = min(xs), min(ys), min(zs)
    cells = {}
    keys = []
    for i in range(n):
        k = (int((xs[i] - x0) / h), int((ys[i] - y0) / h), int((zs[i] - z0) / h))
        keys.append(k)
        cells.setdefault(k, []).append(i)
    # Half of the 26 neighbour offsets plus the cell itself: each cell pair visited once.
    offsets = [(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)
               if (a, b, c) > (0, 0, 0)]
    for (cx, cy, cz), members in cells.items():
        m = len(members)
        for p in range(m):
            i = members[p]
            xi, yi, zi, ri = xs[i], ys[i], zs[i], rs[i]
            for q in range(p + 1, m):
                j = members[q]
                dx, dy, dz, s = xi - xs[j], yi - ys[j], zi - zs[j], ri + rs[j]
                if dx * dx + dy * dy + dz * dz < s * s:
                    yield (i, j) if i < j else (j, i)
        for a, b, c in offsets:
            other = cells.get((cx + a, cy + b, cz + c))
            if not other:
                continue
            for i in members:
                xi, yi, zi, ri = xs[i], ys[i], zs[i], rs[i]
                for j in other:
                    dx, dy, dz, s = xi - xs[j], yi - ys[j], zi - zs[j], ri + rs[j]
                    if dx * dx + dy * dy + dz * dz < s * s:
                        yield (i, j) if i < j else (j, i)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("packing", help="packing CSV (x,y,z,r in metres)")
    ap.add_argument("data", help="LAMMPS data file to write")
    ap.add_argument("--density", type=float, default=2710.0, help="particle density [kg/m^3] (default 2710)")
    ap.add_argument("--youngs-modulus", type=float, default=70e9,
                    help="E of kn = pi r_min^2 E/(r1+r2) [Pa] (default 70e9)")
    ap.add_argument("--margin", type=float, default=2.0,
                    help="box margin beyond the walls on each side, in largest radii (default 2)")
    a = ap.parse_args()

    t0 = time.time()
    xs, ys, zs, rs = read_packing(a.packing)
    n = len(rs)
    lo = [min(v - r for v, r in zip(c, rs)) for c in (xs, ys, zs)]
    hi = [max(v + r for v, r in zip(c, rs)) for c in (xs, ys, zs)]
    rmin, rmax = min(rs), max(rs)
    rmean = sum(rs) / n
    margin = a.margin * rmax

    E = a.youngs_modulus
    ncontact = 0
    kn_sum = 0.0
    kn_lo, kn_hi = math.inf, 0.0
    for i, j in touching_pairs(xs, ys, zs, rs):
        r1, r2 = rs[i], rs[j]
        rm = min(r1, r2)
        kn = math.pi * rm * rm * E / (r1 + r2)
        ncontact += 1
        kn_sum += kn
        kn_lo = min(kn_lo, kn)
        kn_hi = max(kn_hi, kn)
    kn_mean_radius = math.pi * rmean * rmean * E / (2.0 * rmean)
    kn_mean = kn_sum / ncontact if ncontact else kn_mean_radius

    with open(a.data, "w", encoding="utf-8") as f:
        f.write(f"LAMMPS data file from {a.packing} (dempnm bench/lammps/csv_to_data.py)\n\n")
        f.write(f"{n} atoms\n1 atom types\n\n")
        for d, name in enumerate("xyz"):
            f.write(f"{lo[d] - margin:.17g} {hi[d] + margin:.17g} {name}lo {name}hi\n")
        f.write("\nAtoms # sphere\n\n")
        for k in range(n):
            f.write(f"{k + 1} 1 {2.0 * rs[k]:.17g} {a.density:.17g} {xs[k]:.17g} {ys[k]:.17g} {zs[k]:.17g}\n")

    info = {
        "packing": a.packing,
        "data": a.data,
        "particles": n,
        "r_min": rmin,
        "r_mean": rmean,
        "r_max": rmax,
        "touching_pairs": ncontact,
        "contacts_per_particle": 2.0 * ncontact / n,
        "kn_mean": kn_mean,
        "kn_min": kn_lo if ncontact else kn_mean,
        "kn_max": kn_hi if ncontact else kn_mean,
        "kn_mean_radius": kn_mean_radius,
        "skin": 0.3 * rmin,
        "wall_lo": lo,
        "wall_hi": hi,
        "seconds": time.time() - t0,
    }
    print(json.dumps(info))


if __name__ == "__main__":
    main()
