#include "dempnm/lab/localisation.hpp"

#include "dempnm/core/error.hpp"
#include "dempnm/io/atomic_file.hpp"
#include "dempnm/io/json.hpp"
#include "dempnm/io/vtk.hpp"
#include "dempnm/io/vtu_read.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <numbers>
#include <random>
#include <unordered_map>

namespace dempnm::lab {
namespace {

// Shear invariant ε_q = sqrt(2/3 e:e) and volumetric −tr ε of the symmetric part of G.
void invariants(const Mat3& g, double& shear, double& volumetric) {
    const Mat3 e = 0.5 * (g + g.transpose());
    const double tr = e.trace();
    const Mat3 dev = e - (tr / 3.0) * Mat3::Identity();
    shear = std::sqrt(2.0 / 3.0 * dev.cwiseProduct(dev).sum());
    volumetric = -tr;
}

// G = B A⁻¹ from A = Σ Δx Δxᵀ, B = Σ Δu Δxᵀ; false if A is near singular (coplanar points).
bool fit_gradient(const Mat3& a, const Mat3& b, Mat3& g) {
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(a);
    const Vec3 ev = eig.eigenvalues();
    if (!(ev(2) > 0.0) || ev(0) < 1e-3 * ev(2))
        return false;
    g = b * eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
    return true;
}

// Cell list over positions for the neighbour search.
struct Cells {
    Vec3 lo;
    double size = 1;
    int nx = 1, ny = 1, nz = 1;
    std::vector<std::vector<std::size_t>> members;
    int clampc(double v, double l, int n) const {
        return std::clamp(static_cast<int>((v - l) / size), 0, n - 1);
    }
    std::size_t index(int i, int j, int k) const {
        return (static_cast<std::size_t>(k) * static_cast<std::size_t>(ny) +
                static_cast<std::size_t>(j)) *
                   static_cast<std::size_t>(nx) +
               static_cast<std::size_t>(i);
    }
};

Cells make_cells(const std::vector<Vec3>& x, double size) {
    Cells c;
    Vec3 lo = x.front(), hi = x.front();
    for (const Vec3& p : x) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    c.lo = lo;
    c.size = size;
    const Vec3 span = hi - lo;
    c.nx = std::max(1, static_cast<int>(span.x() / size) + 1);
    c.ny = std::max(1, static_cast<int>(span.y() / size) + 1);
    c.nz = std::max(1, static_cast<int>(span.z() / size) + 1);
    c.members.resize(static_cast<std::size_t>(c.nx) * static_cast<std::size_t>(c.ny) *
                     static_cast<std::size_t>(c.nz));
    for (std::size_t i = 0; i < x.size(); ++i)
        c.members[c.index(c.clampc(x[i].x(), lo.x(), c.nx), c.clampc(x[i].y(), lo.y(), c.ny),
                          c.clampc(x[i].z(), lo.z(), c.nz))]
            .push_back(i);
    return c;
}

// The best window over all orientations for the values `v` of the valid particles.
struct Window {
    double mean = 0;
    Vec3 normal = Vec3::UnitZ();
    double dip = 0, azimuth = 0, offset = 0;
};

Window best_window(const std::vector<Vec3>& x, const std::vector<double>& v, double width,
                   double bin, std::size_t min_count) {
    Window best;
    best.mean = -1;
    std::vector<double> s(x.size());
    std::vector<double> sum;
    std::vector<std::size_t> count;
    const double deg = std::numbers::pi / 180.0;
    const int per_window = std::max(1, static_cast<int>(std::lround(width / bin)));
    for (int id = 0; id <= 34; ++id) {
        const double dip = 2.5 * id;
        for (int ia = 0; ia < (id == 0 ? 1 : 18); ++ia) {
            const double az = 10.0 * ia;
            const Vec3 n(std::sin(dip * deg) * std::cos(az * deg),
                         std::sin(dip * deg) * std::sin(az * deg), std::cos(dip * deg));
            double lo = 0, hi = 0;
            for (std::size_t i = 0; i < x.size(); ++i) {
                s[i] = n.dot(x[i]);
                lo = i == 0 ? s[i] : std::min(lo, s[i]);
                hi = i == 0 ? s[i] : std::max(hi, s[i]);
            }
            const auto bins = static_cast<std::size_t>((hi - lo) / bin) + 1;
            sum.assign(bins, 0.0);
            count.assign(bins, 0);
            for (std::size_t i = 0; i < x.size(); ++i) {
                const auto b = std::min(bins - 1, static_cast<std::size_t>((s[i] - lo) / bin));
                sum[b] += v[i];
                ++count[b];
            }
            const auto w = static_cast<std::size_t>(per_window);
            if (bins < w)
                continue;
            double ws = 0;
            std::size_t wc = 0;
            for (std::size_t b = 0; b < bins; ++b) {
                ws += sum[b];
                wc += count[b];
                if (b >= w) {
                    ws -= sum[b - w];
                    wc -= count[b - w];
                }
                if (b + 1 >= w && wc >= min_count && wc > 0) {
                    const double m = ws / static_cast<double>(wc);
                    if (m > best.mean) {
                        best.mean = m;
                        best.normal = n;
                        best.dip = dip;
                        best.azimuth = az;
                        best.offset =
                            lo + (static_cast<double>(b + 1) - 0.5 * static_cast<double>(w)) * bin;
                    }
                }
            }
        }
    }
    return best;
}

double median(std::vector<double> v) {
    if (v.empty())
        return 0;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

double mean_diameter(const std::vector<double>& radius) {
    double sum = 0;
    for (double r : radius)
        sum += 2.0 * r;
    return sum / static_cast<double>(std::max<std::size_t>(1, radius.size()));
}

std::string number(double v) {
    return fmt::format("{:.10g}", v);
}

std::string csv_row(const LocalisationInterval& li) {
    const BandSearch& bs = li.band;
    return li.kind + "," + number(li.strain_from) + "," + number(li.strain_to) + "," +
           number(li.specimen_shear) + "," + number(li.specimen_volumetric) + "," +
           number(li.median_shear) + "," + number(li.shear_cov) + "," + number(bs.contrast) + "," +
           number(bs.noise_mean) + "," + number(bs.noise_max) + "," + bs.pattern + "," +
           number(bs.dip_deg) + "," + number(bs.azimuth_deg) + "," + number(bs.share) + "," +
           number(bs.shear_inside) + "," + number(bs.shear_outside) + "," +
           number(bs.volumetric_inside) + "," + number(bs.volumetric_outside) + "\n";
}

io::JsonObject interval_json(const LocalisationInterval& li) {
    const BandSearch& b = li.band;
    io::JsonObject band;
    band.add("pattern", b.pattern)
        .add("contrast", b.contrast)
        .add("noise_mean", b.noise_mean)
        .add("noise_max", b.noise_max)
        .add("dip_deg", b.dip_deg)
        .add("azimuth_deg", b.azimuth_deg)
        .add("width_m", b.width)
        .add("share", b.share)
        .add("shear_inside", b.shear_inside)
        .add("shear_outside", b.shear_outside)
        .add("volumetric_inside", b.volumetric_inside)
        .add("volumetric_outside", b.volumetric_outside);
    io::JsonObject j;
    j.add("strain_from", li.strain_from)
        .add("strain_to", li.strain_to)
        .add("specimen_shear", li.specimen_shear)
        .add("specimen_volumetric", li.specimen_volumetric)
        .add("median_shear", li.median_shear)
        .add("shear_cov", li.shear_cov)
        .add("band", band);
    return j;
}

} // namespace

ParticleFrame read_particle_frame(const std::filesystem::path& vtu, double axial_strain) {
    const io::VtuPoints p = io::read_vtu_points(vtu);
    ParticleFrame f;
    f.axial_strain = axial_strain;
    f.x = p.points;
    f.radius = p.array("radius");
    const std::vector<double>& id = p.array("id");
    f.id.resize(id.size());
    for (std::size_t i = 0; i < id.size(); ++i)
        f.id[i] = static_cast<std::int64_t>(id[i]);
    return f;
}

LocalStrainField local_strain(const ParticleFrame& a, const ParticleFrame& b,
                              double neighbour_radius) {
    std::unordered_map<std::int64_t, std::size_t> in_b;
    for (std::size_t i = 0; i < b.id.size(); ++i)
        in_b.emplace(b.id[i], i);
    // Matched particles, in a's order.
    std::vector<Vec3> xa, u;
    LocalStrainField f;
    for (std::size_t i = 0; i < a.id.size(); ++i) {
        const auto it = in_b.find(a.id[i]);
        if (it == in_b.end())
            continue;
        xa.push_back(a.x[i]);
        u.push_back(b.x[it->second] - a.x[i]);
        f.id.push_back(a.id[i]);
        f.x.push_back(b.x[it->second]);
        f.radius.push_back(a.radius[i]);
    }
    const std::size_t n = xa.size();
    if (n < 5)
        throw InputError(fmt::format("localisation: {} particles common to the snapshots at "
                                     "strain {} and {}, expected at least 5",
                                     n, a.axial_strain, b.axial_strain));
    f.mean_diameter = mean_diameter(f.radius);
    // The specimen's best fit.
    Vec3 xc = Vec3::Zero(), uc = Vec3::Zero();
    for (std::size_t i = 0; i < n; ++i) {
        xc += xa[i];
        uc += u[i];
    }
    xc /= static_cast<double>(n);
    uc /= static_cast<double>(n);
    Mat3 sa = Mat3::Zero(), sb = Mat3::Zero();
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3 dx = xa[i] - xc;
        sa += dx * dx.transpose();
        sb += (u[i] - uc) * dx.transpose();
    }
    if (fit_gradient(sa, sb, f.specimen_gradient))
        invariants(f.specimen_gradient, f.specimen_shear, f.specimen_volumetric);
    // Each particle's neighbourhood.
    f.shear.assign(n, 0.0);
    f.volumetric.assign(n, 0.0);
    f.valid.assign(n, 0);
    std::vector<int> count(n, 0);
    const Cells cells = make_cells(xa, neighbour_radius);
    const double r2 = neighbour_radius * neighbour_radius;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        const int ci = cells.clampc(xa[i].x(), cells.lo.x(), cells.nx);
        const int cj = cells.clampc(xa[i].y(), cells.lo.y(), cells.ny);
        const int ck = cells.clampc(xa[i].z(), cells.lo.z(), cells.nz);
        Mat3 na = Mat3::Zero(), nb = Mat3::Zero();
        int neighbours = 0;
        for (int k = std::max(0, ck - 1); k <= std::min(cells.nz - 1, ck + 1); ++k)
            for (int j = std::max(0, cj - 1); j <= std::min(cells.ny - 1, cj + 1); ++j)
                for (int ii = std::max(0, ci - 1); ii <= std::min(cells.nx - 1, ci + 1); ++ii)
                    for (std::size_t m : cells.members[cells.index(ii, j, k)]) {
                        if (m == i)
                            continue;
                        const Vec3 dx = xa[m] - xa[i];
                        if (dx.squaredNorm() > r2)
                            continue;
                        na += dx * dx.transpose();
                        nb += (u[m] - u[i]) * dx.transpose();
                        ++neighbours;
                    }
        Mat3 g;
        count[i] = neighbours;
        if (neighbours >= 4 && fit_gradient(na, nb, g)) {
            invariants(g, f.shear[i], f.volumetric[i]);
            f.valid[i] = 1;
        }
    }
    // A particle at the boundary sees neighbours on one side only, which biases its fit (its
    // eps_q comes out about twice the core's): it is left out.
    std::vector<int> sorted = count;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n / 2),
                     sorted.end());
    const double full = sorted[n / 2];
    for (std::size_t i = 0; i < n; ++i)
        if (count[i] < 0.75 * full)
            f.valid[i] = 0;
    return f;
}

BandSearch find_band(const LocalStrainField& f, const BandParams& p) {
    std::vector<Vec3> x;
    std::vector<double> q, v;
    Vec3 c = Vec3::Zero();
    for (std::size_t i = 0; i < f.x.size(); ++i)
        if (f.valid[i]) {
            x.push_back(f.x[i]);
            q.push_back(f.shear[i]);
            v.push_back(f.volumetric[i]);
            c += f.x[i];
        }
    BandSearch out;
    if (x.size() < 10)
        return out;
    c /= static_cast<double>(x.size());
    for (Vec3& xi : x)
        xi -= c;
    double mean = 0;
    for (double qi : q)
        mean += qi;
    mean /= static_cast<double>(q.size());
    if (!(mean > 0))
        return out;
    const double width = p.window_diameters * f.mean_diameter;
    const double bin = 0.5 * f.mean_diameter;
    const auto min_count =
        static_cast<std::size_t>(std::ceil(p.min_share * static_cast<double>(x.size())));
    const Window w = best_window(x, q, width, bin, min_count);
    out.contrast = w.mean / mean;
    out.normal = w.normal;
    out.dip_deg = w.dip;
    out.azimuth_deg = w.azimuth;
    out.offset = w.offset;
    out.width = width;
    // Noise: the same search on shuffled values (Fisher–Yates, a fixed seed).
    std::mt19937_64 rng(p.seed);
    std::vector<double> shuffled = q;
    double noise_sum = 0;
    for (int k = 0; k < p.shuffles; ++k) {
        for (std::size_t i = shuffled.size() - 1; i > 0; --i)
            std::swap(shuffled[i], shuffled[static_cast<std::size_t>(rng() % (i + 1))]);
        const double cn = best_window(x, shuffled, width, bin, min_count).mean / mean;
        noise_sum += cn;
        out.noise_max = std::max(out.noise_max, cn);
    }
    out.noise_mean = p.shuffles > 0 ? noise_sum / p.shuffles : 0.0;
    // Inside and outside the band.
    double qi = 0, qo = 0, vi = 0, vo = 0;
    std::size_t ni = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double s = w.normal.dot(x[i]) - w.offset;
        if (std::abs(s) <= 0.5 * width) {
            qi += q[i];
            vi += v[i];
            ++ni;
        } else {
            qo += q[i];
            vo += v[i];
        }
    }
    const std::size_t no = x.size() - ni;
    out.share = static_cast<double>(ni) / static_cast<double>(x.size());
    out.shear_inside = ni ? qi / static_cast<double>(ni) : 0.0;
    out.volumetric_inside = ni ? vi / static_cast<double>(ni) : 0.0;
    out.shear_outside = no ? qo / static_cast<double>(no) : 0.0;
    out.volumetric_outside = no ? vo / static_cast<double>(no) : 0.0;
    const bool pattern = out.contrast >= p.contrast_threshold && out.contrast > out.noise_max;
    out.pattern = !pattern                           ? "uniform"
                  : out.dip_deg < p.band_min_dip_deg ? "bulging"
                                                     : "shear band";
    return out;
}

std::vector<LocalisationInterval> analyse_localisation(const std::filesystem::path& run_dir,
                                                       const LocalisationParams& p) {
    const std::vector<io::PvdEntry> entries = io::read_pvd(run_dir / "particles.pvd");
    if (entries.size() < 2)
        throw InputError((run_dir / "particles.pvd").string() + ": " +
                         std::to_string(entries.size()) +
                         " snapshot(s), expected at least 2 (the start and end of the shear)");
    std::vector<ParticleFrame> frames;
    for (const io::PvdEntry& e : entries)
        frames.push_back(read_particle_frame(e.file, e.time));
    struct Pair {
        std::string kind;
        std::size_t a, b;
    };
    std::vector<Pair> pairs;
    for (std::size_t k = 0; k + 1 < frames.size(); ++k)
        pairs.push_back({"interval", k, k + 1});
    const std::size_t last = frames.size() - 1;
    pairs.push_back({"whole", 0, last});
    std::size_t start = 0;
    for (std::size_t k = 0; k < last; ++k)
        if (frames[k].axial_strain <= frames[last].axial_strain - p.critical_window + 1e-9)
            start = k;
    pairs.push_back({"critical", start, last});

    std::vector<LocalisationInterval> out;
    io::PvdSeries series(run_dir / "strain.pvd");
    std::string csv =
        "kind,strain_from,strain_to,specimen_shear,specimen_volumetric,median_shear,shear_cov,"
        "contrast,noise_mean,noise_max,pattern,dip_deg,azimuth_deg,band_share,shear_inside,"
        "shear_outside,volumetric_inside,volumetric_outside\n";
    // The whole shear and the critical window may be an interval already (few snapshots): each
    // pair of snapshots is analysed once.
    std::map<std::pair<std::size_t, std::size_t>, LocalisationInterval> done;
    for (const Pair& pr : pairs) {
        const ParticleFrame& a = frames[pr.a];
        const ParticleFrame& b = frames[pr.b];
        if (const auto it = done.find({pr.a, pr.b}); it != done.end()) {
            LocalisationInterval li = it->second;
            li.kind = pr.kind;
            csv += csv_row(li);
            out.push_back(std::move(li));
            continue;
        }
        const LocalStrainField f =
            local_strain(a, b, p.neighbour_diameters * mean_diameter(a.radius));
        LocalisationInterval li;
        li.kind = pr.kind;
        li.strain_from = a.axial_strain;
        li.strain_to = b.axial_strain;
        li.specimen_shear = f.specimen_shear;
        li.specimen_volumetric = f.specimen_volumetric;
        std::vector<double> q;
        double s1 = 0, s2 = 0;
        for (std::size_t i = 0; i < f.shear.size(); ++i)
            if (f.valid[i]) {
                q.push_back(f.shear[i]);
                s1 += f.shear[i];
                s2 += f.shear[i] * f.shear[i];
            }
        li.median_shear = median(q);
        if (!q.empty()) {
            const double m = s1 / static_cast<double>(q.size());
            const double var = std::max(0.0, s2 / static_cast<double>(q.size()) - m * m);
            li.shear_cov = m > 0 ? std::sqrt(var) / m : 0.0;
        }
        li.band = find_band(f, p.band);
        csv += csv_row(li);
        if (pr.kind == "interval") {
            io::VtkMesh mesh = io::point_cloud(f.x);
            std::vector<double> id(f.id.size());
            for (std::size_t i = 0; i < f.id.size(); ++i)
                id[i] = static_cast<double>(f.id[i]);
            mesh.point_data.push_back(io::scalar_array("id", std::move(id)));
            mesh.point_data.push_back(io::scalar_array("radius", f.radius));
            mesh.point_data.push_back(io::scalar_array("shear_strain", f.shear));
            mesh.point_data.push_back(io::scalar_array("volumetric_strain", f.volumetric));
            mesh.point_data.push_back(
                io::scalar_array("core", std::vector<double>(f.valid.begin(), f.valid.end())));
            const std::string name = fmt::format("vtk/strain_{:06d}.vtu", pr.b);
            io::write_vtu(run_dir / name, mesh);
            series.add(b.axial_strain, name);
        }
        done.emplace(std::make_pair(pr.a, pr.b), li);
        out.push_back(std::move(li));
    }
    io::write_text_file(run_dir / "localisation.csv", csv);
    io::JsonObject j;
    j.add("neighbour_diameters", p.neighbour_diameters)
        .add("window_diameters", p.band.window_diameters)
        .add("shuffles", p.band.shuffles)
        .add("contrast_threshold", p.band.contrast_threshold)
        .add("whole", interval_json(out[out.size() - 2]))
        .add("critical", interval_json(out.back()));
    io::write_text_file(run_dir / "localisation.json", j.pretty() + "\n");
    return out;
}

} // namespace dempnm::lab
