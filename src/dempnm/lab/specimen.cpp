#include "dempnm/lab/specimen.hpp"

#include "dempnm/core/error.hpp"
#include "dempnm/core/timer.hpp"
#include "dempnm/dem/measure.hpp"
#include "dempnm/lab/cloud.hpp"
#include "dempnm/lab/specimen_boundary.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <fstream>
#include <sstream>

namespace dempnm::lab {

using dem::System;

std::vector<ParamSpec> specimen_schema() {
    return {
        integer_param("specimen.particles", 20258, 10, 10000000, "number of spheres"),
        number_param("specimen.d_min", "m", 11.7e-6, 1e-9, 10.0, "smallest diameter (uniform grading)"),
        number_param("specimen.d_max", "m", 34.5e-6, 1e-9, 10.0, "largest diameter (uniform grading)"),
        text_param("specimen.grading_curve", "", {},
                   "CSV grading curve 'diameter_m,percent_passing' (by mass); empty = uniform"),
        text_param("specimen.mould", "cylinder", {"cylinder", "box"},
                   "cylindrical mould or cuboid box with six walls"),
        number_param("specimen.aspect_ratio", "-", 2.0, 0.2, 10.0,
                     "final height / diameter (box: height / width)"),
        number_param("specimen.loose_solid_fraction", "-", 0.40, 0.05, 0.45,
                     "solid fraction of the generated loose cloud"),
        integer_param("specimen.seed", 1, 0, 9007199254740991, "random seed"),
        number_param("settling.gravity_stress_ratio", "-", 4.0, 0.0, 100.0,
                     "scaled settling gravity: self-weight stress at the bottom / target stress "
                     "(real gravity is negligible at 10 um)"),
        number_param("settling.unbalanced_force_ratio", "-", 0.5, 1e-6, 10.0,
                     "settling ends below this unbalanced-force ratio"),
        number_param("compression.target_stress", "Pa", 80e3, 1.0, 1e9,
                     "isotropic stress (top platen and mould)"),
        number_param("compression.target_void_ratio", "-", 0.66, 0.0, 5.0,
                     "void ratio to reach by lowering friction; 0 = densest (friction 0)"),
        number_param("compression.void_ratio_tolerance", "-", 0.01, 1e-4, 1.0,
                     "allowed |e - target|"),
        number_param("compression.stress_tolerance", "Pa", 2e3, 1e-3, 1e9,
                     "allowed |stress - target| at equilibrium"),
        number_param("compression.final_unbalanced_force_ratio", "-", 1e-3, 1e-7, 1.0,
                     "relaxation ends below this unbalanced-force ratio"),
        number_param("compression.final_friction", "-", 0.5, 0.0, 10.0,
                     "inter-particle friction restored after compression"),
        number_param("compression.stiffness_scale", "-", 0.01, 1e-6, 1.0,
                     "contact stiffness factor during settling and compression (restored for "
                     "the final relaxation)"),
        number_param("compression.max_strain_rate", "1/s", 2000.0, 1e-6, 1e9,
                     "cap on the servo walls' speed / specimen size"),
        integer_param("run.max_steps", 20000000, 1, 4000000000000, "step limit of the whole preparation"),
        integer_param("output.snapshot_interval", 20000, 0, 4000000000000,
                      "steps between ParaView snapshots (0 = at stage ends only)"),
    };
}

SpecimenParams specimen_params(const ParamSet& p) {
    SpecimenParams s;
    s.particles = p.integer("specimen.particles");
    s.d_min = p.number("specimen.d_min");
    s.d_max = p.number("specimen.d_max");
    if (s.d_min > s.d_max)
        throw InputError("specimen.d_min = " + std::to_string(s.d_min) +
                         " is larger than specimen.d_max = " + std::to_string(s.d_max));
    s.grading_curve = p.text("specimen.grading_curve");
    s.mould = p.text("specimen.mould");
    s.aspect_ratio = p.number("specimen.aspect_ratio");
    s.loose_solid_fraction = p.number("specimen.loose_solid_fraction");
    s.seed = static_cast<std::uint64_t>(p.integer("specimen.seed"));
    s.gravity_stress_ratio = p.number("settling.gravity_stress_ratio");
    s.settle_unbalanced_force_ratio = p.number("settling.unbalanced_force_ratio");
    s.target_stress = p.number("compression.target_stress");
    s.target_void_ratio = p.number("compression.target_void_ratio");
    s.void_ratio_tolerance = p.number("compression.void_ratio_tolerance");
    s.stress_tolerance = p.number("compression.stress_tolerance");
    s.final_unbalanced_force_ratio = p.number("compression.final_unbalanced_force_ratio");
    s.final_friction = p.number("compression.final_friction");
    s.max_strain_rate = p.number("compression.max_strain_rate");
    s.stiffness_scale = p.number("compression.stiffness_scale");
    s.max_steps = p.integer("run.max_steps");
    s.snapshot_interval = p.integer("output.snapshot_interval");
    return s;
}

std::vector<GradingPoint> read_grading_curve(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw InputError(path + ": cannot open grading curve");
    std::string line;
    std::size_t no = 0;
    std::vector<GradingPoint> curve;
    bool header = false;
    while (std::getline(in, line)) {
        ++no;
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        if (!header) {
            if (line.rfind("diameter_m,percent_passing", 0) != 0)
                throw InputError(path + ":" + std::to_string(no) + ": header is '" + line +
                                 "', expected 'diameter_m,percent_passing'");
            header = true;
            continue;
        }
        std::istringstream ss(line);
        GradingPoint g{};
        char comma = 0;
        if (!(ss >> g.diameter >> comma >> g.percent_passing) || comma != ',' ||
            !(ss >> std::ws).eof())
            throw InputError(path + ":" + std::to_string(no) + ": '" + line +
                             "', expected 'diameter_m,percent_passing' numbers");
        curve.push_back(g);
    }
    try {
        Rng probe(0);
        (void)sample_grading_curve(1, curve, probe);
    } catch (const InputError& e) {
        throw InputError(path + ": " + e.what());
    }
    return curve;
}

void SpecimenGeometry::update_areas(System& s) const {
    SpecimenBoundary::rigid(s).update_areas(s);
}

SpecimenMeasures SpecimenGeometry::measure(const System& s) const {
    SpecimenMeasures m;
    const SpecimenBoundary b = SpecimenBoundary::rigid(s);
    m.height = b.height(s);
    m.volume = b.volume(s);
    m.radial_stress = b.lateral_stress(s);
    if (cylinder) {
        m.radius = s.cylinders[0].radius;
    } else {
        m.width_x = s.planes[3].point.x() - s.planes[2].point.x();
        m.width_y = s.planes[5].point.y() - s.planes[4].point.y();
    }
    m.axial_stress = s.planes[1].stress();
    for (double r : s.particles.radius) m.solid_volume += 4.0 / 3.0 * pi * r * r * r;
    m.void_ratio = m.volume / m.solid_volume - 1.0;
    m.porosity = 1.0 - m.solid_volume / m.volume;
    m.unbalanced_force_ratio = dem::unbalanced_force_ratio(s);
    const auto cc = dem::count_contacts(s);
    m.coordination = cc.coordination;
    m.mechanical_coordination = cc.mechanical_coordination;
    return m;
}

namespace {

constexpr std::int64_t chunk = 500;

dem::PlaneWall plane(const std::string& name, const Vec3& point, const Vec3& normal) {
    dem::PlaneWall w;
    w.name = name;
    w.point = point;
    w.normal = normal;
    return w;
}

class Preparation {
  public:
    Preparation(const SpecimenParams& p, System& s, double density, const PreparationObserver& obs)
        : p_(p), s_(s), density_(density), obs_(obs) {
        geo_.cylinder = p.mould == "cylinder";
    }

    PreparationReport run() {
        Timer timer;
        generate();
        const double modulus = s_.contact.youngs_modulus;
        const double wall_kn = s_.wall_contact.normal_stiffness;
        s_.contact.youngs_modulus = modulus * p_.stiffness_scale;
        s_.wall_contact.normal_stiffness = wall_kn * p_.stiffness_scale;
        s_.list_valid = false;
        settle();
        compress();
        s_.contact.youngs_modulus = modulus;
        s_.wall_contact.normal_stiffness = wall_kn;
        s_.list_valid = false; // the pair stiffnesses are cached in the list
        s_.dt = 0.0;
        relax();
        report_.final = geo_.measure(s_);
        report_.steps = s_.step_count;
        report_.seconds = timer.seconds();
        return report_;
    }

  private:
    void generate() {
        Rng rng(p_.seed);
        const auto n = static_cast<std::size_t>(p_.particles);
        std::vector<double> d = p_.grading_curve.empty()
                                    ? sample_uniform_diameters(n, p_.d_min, p_.d_max, rng)
                                    : sample_grading_curve(n, read_grading_curve(p_.grading_curve), rng);
        report_.grading = grading_figures(d);
        std::vector<double> r(n);
        double vs = 0.0;
        for (std::size_t k = 0; k < n; ++k) {
            r[k] = 0.5 * d[k];
            vs += 4.0 / 3.0 * pi * r[k] * r[k] * r[k];
        }
        const double e_final = p_.target_void_ratio > 0.0 ? p_.target_void_ratio : 0.6;
        const double v_final = vs * (1.0 + e_final);
        CloudRegion region;
        region.cylinder = geo_.cylinder;
        double footprint = 0.0;
        if (geo_.cylinder) {
            // V = π R² · (2 a R)
            region.radius = std::cbrt(v_final / (2.0 * pi * p_.aspect_ratio));
            footprint = pi * region.radius * region.radius;
        } else {
            const double w = std::cbrt(v_final / p_.aspect_ratio);
            region.half_x = region.half_y = 0.5 * w;
            footprint = w * w;
        }
        region.height = vs / (p_.loose_solid_fraction * footprint);
        final_height_ = v_final / footprint;
        const Cloud cloud = generate_cloud(r, region, rng);
        s_.particles = dem::ParticleStore{};
        for (std::size_t k = 0; k < n; ++k)
            s_.particles.add(cloud.centres[k], r[k], density_, static_cast<std::int64_t>(k));
        s_.planes.clear();
        s_.cylinders.clear();
        s_.planes.push_back(plane("bottom", Vec3::Zero(), Vec3::UnitZ()));
        s_.planes.push_back(plane("top", Vec3(0, 0, cloud.height), -Vec3::UnitZ()));
        if (geo_.cylinder) {
            dem::CylinderWall c;
            c.radius = region.radius;
            s_.cylinders.push_back(c);
        } else {
            s_.planes.push_back(plane("-x", Vec3(-region.half_x, 0, 0), Vec3::UnitX()));
            s_.planes.push_back(plane("+x", Vec3(region.half_x, 0, 0), -Vec3::UnitX()));
            s_.planes.push_back(plane("-y", Vec3(0, -region.half_y, 0), Vec3::UnitY()));
            s_.planes.push_back(plane("+y", Vec3(0, region.half_y, 0), -Vec3::UnitY()));
        }
        s_.list_valid = false;
        s_.dt = 0.0;
        geo_.update_areas(s_);
    }

    void observe(const std::string& stage, double fraction) {
        geo_.update_areas(s_);
        last_ = geo_.measure(s_);
        if (obs_) obs_(stage, s_, last_, fraction);
    }

    void check_budget(const std::string& stage) const {
        if (s_.step_count > p_.max_steps)
            throw NumericalError(stage + ": step limit run.max_steps = " +
                                 std::to_string(p_.max_steps) + " reached (void ratio " +
                                 std::to_string(last_.void_ratio) + ", axial stress " +
                                 std::to_string(last_.axial_stress) + " Pa, unbalanced force " +
                                 std::to_string(last_.unbalanced_force_ratio) + ")");
    }

    void settle() {
        // Self-weight stress at the bottom: ρ (1 − n) g' H with the final height H and n = e/(1+e).
        const double e_final = p_.target_void_ratio > 0.0 ? p_.target_void_ratio : 0.6;
        const double h_final = final_height_;
        report_.gravity = p_.gravity_stress_ratio * p_.target_stress /
                          (density_ / (1.0 + e_final) * h_final);
        s_.integrator.gravity = Vec3(0, 0, -report_.gravity);
        const std::int64_t start = s_.step_count;
        const double friction = s_.contact.friction;
        // Settled: the bottom platen carries the weight (the mould is frictionless) and the
        // centre of mass has stopped sinking. The unbalanced-force ratio is only reported here:
        // rattlers rolling on the surface keep it high long after the deposit has formed.
        double weight = 0.0, r_mean = 0.0;
        for (std::size_t k = 0; k < s_.particles.size(); ++k) {
            weight += s_.particles.mass[k] * report_.gravity;
            r_mean += s_.particles.radius[k];
        }
        r_mean /= static_cast<double>(s_.particles.size());
        // Free fall of the cloud's top under locally damped gravity (acceleration (1 − α) g'):
        // t = sqrt(2 H0 / ((1 − α) g')). Settling lasts at least that and ends once the deposit is
        // carried and still, or twice that long: a frictional deposit without rolling resistance
        // keeps creeping slowly, and the compression that follows consolidates it anyway.
        // The cloud's top falls from H0 to about 1.1 H_final (a loose deposit).
        const double h0 = s_.planes[1].point.z() - s_.planes[0].point.z();
        const double fall = std::max(h0 - 1.1 * final_height_, 0.1 * h0);
        const double fall_time =
            std::sqrt(2.0 * fall / ((1.0 - s_.integrator.local_damping) * report_.gravity));
        const double t0 = s_.time;
        std::deque<double> zcm;
        for (;;) {
            s_.run(chunk);
            observe("settling", 0.1 * std::min(1.0, static_cast<double>(s_.step_count - start) / 5e5));
            double z = 0.0, m = 0.0;
            for (std::size_t k = 0; k < s_.particles.size(); ++k) {
                z += s_.particles.mass[k] * s_.particles.position[k].z();
                m += s_.particles.mass[k];
            }
            zcm.push_back(z / m);
            if (zcm.size() > 10) zcm.pop_front();
            const bool carried = s_.planes[0].normal_force > 0.95 * weight;
            const bool still = zcm.size() == 10 && zcm.front() - zcm.back() < 0.02 * r_mean;
            const double elapsed = s_.time - t0;
            if (elapsed > fall_time &&
                ((carried && still &&
                  last_.unbalanced_force_ratio < p_.settle_unbalanced_force_ratio) ||
                 elapsed > 2.0 * fall_time)) {
                report_.settled_bottom_load_ratio = s_.planes[0].normal_force / weight;
                break;
            }
            check_budget("settling");
        }
        s_.contact.friction = friction;
        report_.settle_steps = s_.step_count - start;
        // Gravity off for compression: its stress (ρ g' H ≈ 1 kPa) would bias the 80 kPa state.
        s_.integrator.gravity = Vec3::Zero();
        // Bring the top platen down to the surface of the settled specimen.
        double ztop = 0.0;
        for (std::size_t k = 0; k < s_.particles.size(); ++k)
            ztop = std::max(ztop, s_.particles.position[k].z() + s_.particles.radius[k]);
        s_.planes[1].point.z() = ztop;
        s_.list_valid = false;
        observe("settling", 0.1);
        report_.settled_void_ratio = last_.void_ratio;
    }

    void set_servos() {
        const double rate = p_.max_strain_rate;
        auto& top = s_.planes[1];
        top.control = dem::WallControl::servo;
        top.servo.target_stress = p_.target_stress;
        top.servo.max_speed = rate * last_.height;
        if (geo_.cylinder) {
            auto& c = s_.cylinders[0];
            c.control = dem::WallControl::servo;
            c.servo.target_stress = p_.target_stress;
            c.servo.max_speed = rate * c.radius;
        } else {
            for (int k = 2; k < 6; ++k) {
                auto& w = s_.planes[static_cast<std::size_t>(k)];
                w.control = dem::WallControl::servo;
                w.servo.target_stress = p_.target_stress;
                w.servo.max_speed = rate * 0.5 * (k < 4 ? last_.width_x : last_.width_y);
            }
        }
    }

    bool stresses_on_target() const {
        return std::abs(last_.axial_stress - p_.target_stress) <= p_.stress_tolerance &&
               std::abs(last_.radial_stress - p_.target_stress) <= p_.stress_tolerance;
    }

    /// Run under servo control at friction μ until the stresses are on target, the unbalanced
    /// force is below `ufr` and the void ratio has stopped changing (less than a tenth of the
    /// void-ratio tolerance over the last 10 chunks), or `max_stage_steps` have passed with the
    /// stresses on target.
    void equilibrate(const std::string& stage, double mu, double ufr, double f0, double f1) {
        s_.contact.friction = mu;
        std::deque<double> history;
        const std::int64_t start = s_.step_count;
        const std::int64_t max_stage_steps = 400000;
        for (;;) {
            set_servos();
            s_.run(chunk);
            const double done =
                std::min(1.0, static_cast<double>(s_.step_count - start) / static_cast<double>(max_stage_steps));
            observe(stage, f0 + (f1 - f0) * done);
            history.push_back(last_.void_ratio);
            if (history.size() > 10) history.pop_front();
            const bool steady = history.size() == 10 &&
                                std::abs(history.front() - history.back()) <
                                    0.1 * p_.void_ratio_tolerance;
            if (stresses_on_target() && last_.unbalanced_force_ratio < ufr && steady) break;
            if (stresses_on_target() && steady && s_.step_count - start > max_stage_steps &&
                ufr >= 1e-2)
                break; // a creeping frictional packing: good enough for an intermediate rung
            check_budget(stage);
        }
    }

    /// The void ratio once the contact stiffness is restored for the final relaxation. The
    /// contacts store the elastic energy W = ½ Σ kn δ², and a linear-elastic packing under the
    /// mean stress p holds W = ½ p ΔV (Clapeyron), so its elastic volumetric strain is
    /// ε_v = Σ kn δ² / (p V); restoring the stiffness shrinks the overlaps by the factor
    /// stiffness_scale and the specimen swells by ε_v (1 − stiffness_scale). At 1 % stiffness and
    /// 80 kPa (overlaps ~1e-3 of a radius) that is Δe ≈ 0.002 for the paper's grading.
    double restored_void_ratio() const {
        double energy2 = 0.0; // 2 W = Σ kn δ²
        for (std::size_t c = 0; c < s_.pairs.size(); ++c) {
            const double overlap = s_.pairs.overlap[c];
            if (overlap > 0.0)
                energy2 += s_.pairs.normal_stiffness[c] * overlap * overlap;
        }
        const double p = (last_.axial_stress + 2.0 * last_.radial_stress) / 3.0;
        if (!(p > 0.0) || !(last_.volume > 0.0))
            return last_.void_ratio;
        const double strain = energy2 / (p * last_.volume) * (1.0 - p_.stiffness_scale);
        return (1.0 + last_.void_ratio) * (1.0 + strain) - 1.0;
    }

    void compress() {
        const std::int64_t start = s_.step_count;
        const double e_target = p_.target_void_ratio;
        // Aim at half the tolerance: the final relaxation (full stiffness, final friction) still
        // moves the void ratio a little.
        const double tol = 0.5 * p_.void_ratio_tolerance;
        std::vector<double> ladder = {0.3, 0.2, 0.12, 0.08, 0.05, 0.03, 0.015, 0.0};
        // Rungs above the final friction make no sense (the final state could not hold them).
        ladder.erase(std::remove_if(ladder.begin(), ladder.end(),
                                    [&](double m) { return m > p_.final_friction; }),
                     ladder.end());
        if (p_.final_friction < 0.3 && (ladder.empty() || ladder.front() < p_.final_friction))
            ladder.insert(ladder.begin(), p_.final_friction);
        if (e_target <= 0.0) ladder = {0.0};
        double mu_prev = ladder.front();
        for (std::size_t k = 0; k < ladder.size(); ++k) {
            double mu = ladder[k];
            System before = s_;
            const double f0 = 0.1 + 0.8 * static_cast<double>(k) / static_cast<double>(ladder.size());
            const double f1 = 0.1 + 0.8 * static_cast<double>(k + 1) / static_cast<double>(ladder.size());
            equilibrate("compression", mu, 2e-2, f0, f1);
            double e = restored_void_ratio();
            report_.friction_ladder.emplace_back(mu, e);
            if (k == 0) report_.loosest_void_ratio = e;
            if (e_target <= 0.0) {
                report_.compression_friction = mu;
                break;
            }
            if (k == 0 && e < e_target - tol)
                throw InputError("compression.target_void_ratio = " + std::to_string(e_target) +
                                 " is too loose for this grading and procedure: compression at "
                                 "friction " + std::to_string(mu) + " already gives e = " +
                                 std::to_string(e) + "; reachable void ratios are below " +
                                 std::to_string(e + tol));
            // Overshoot: go back to the last state above the target and bisect the friction
            // between the rung that overshot (lo) and the last one above the target (hi).
            if (e < e_target - tol) {
                double lo = mu, hi = mu_prev;
                System best = s_;
                double best_e = e;
                for (int b = 0; b < 5 && std::abs(e - e_target) > tol; ++b) {
                    s_ = before;
                    mu = 0.5 * (lo + hi);
                    equilibrate("compression", mu, 2e-2, f0, f1);
                    e = restored_void_ratio();
                    report_.friction_ladder.emplace_back(mu, e);
                    if (std::abs(e - e_target) < std::abs(best_e - e_target)) {
                        best = s_;
                        best_e = e;
                    }
                    if (e < e_target - tol) {
                        lo = mu;
                    } else if (e > e_target + tol) {
                        hi = mu;
                        before = s_;
                    }
                }
                if (std::abs(e - e_target) > tol) { // keep the closest state; the summary says so
                    s_ = best;
                    e = best_e;
                }
                report_.compression_friction = mu;
                break;
            }
            if (std::abs(e - e_target) <= tol) {
                report_.compression_friction = mu;
                break;
            }
            if (k + 1 == ladder.size())
                throw InputError("compression.target_void_ratio = " + std::to_string(e_target) +
                                 " is too dense for this grading and procedure: the densest state "
                                 "(friction 0) has e = " + std::to_string(e) +
                                 "; reachable void ratios are " + std::to_string(e) + " to " +
                                 std::to_string(report_.loosest_void_ratio));
            mu_prev = mu;
        }
        report_.compression_steps = s_.step_count - start;
    }

    void relax() {
        const std::int64_t start = s_.step_count;
        equilibrate("relaxation", p_.final_friction, p_.final_unbalanced_force_ratio, 0.9, 1.0);
        report_.relax_steps = s_.step_count - start;
    }

    const SpecimenParams& p_;
    System& s_;
    double density_;
    const PreparationObserver& obs_;
    SpecimenGeometry geo_;
    double final_height_ = 0.0;
    SpecimenMeasures last_;
    PreparationReport report_;
};

} // namespace

PreparationReport prepare_specimen(const SpecimenParams& params, System& s, double density,
                                   const PreparationObserver& observer) {
    Preparation prep(params, s, density, observer);
    return prep.run();
}

} // namespace dempnm::lab
