#include "dempnm/lab/oedometer.hpp"

#include "dempnm/core/bytes.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/core/interrupt.hpp"
#include "dempnm/core/progress.hpp"
#include "dempnm/core/timer.hpp"
#include "dempnm/dem/measure.hpp"
#include "dempnm/dem/pair_kernel.hpp"
#include "dempnm/io/atomic_file.hpp"
#include "dempnm/io/checkpoint.hpp"
#include "dempnm/lab/specimen_test.hpp"
#include "dempnm/lab/stages.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace dempnm::lab {

std::vector<ParamSpec> oedometer_schema() {
    const auto n = [](const char* key, const char* unit, double def, double lo, double hi,
                      const char* doc) {
        return number_param(std::string("oedometer.") + key, unit, def, lo, hi, doc);
    };
    const auto i = [](const char* key, std::int64_t def, std::int64_t lo, std::int64_t hi,
                      const char* doc) {
        return integer_param(std::string("oedometer.") + key, def, lo, hi, doc);
    };
    return {
        n("seating_stress", "Pa", 10e3, 1e-3, 1e9, "isotropic stress before the loading (> 0)"),
        n("axial_strain_target", "-", 0.05, 1e-5, 0.5, "the loading ends at this axial strain"),
        n("vertical_stress_target", "Pa", 4e6, 0.0, 1e10,
          "... or at this vertical stress (0 = the strain target only)"),
        n("unload_stress", "Pa", 0.0, 0.0, 1e10,
          "then unload to this vertical stress (0 = no unloading)"),
        n("inertial_number", "-", 1e-3, 1e-7, 1.0,
          "I = rate d50 sqrt(rho/seating_stress) setting the strain rate"),
        n("strain_rate", "1/s", 0.0, 0.0, 1e9, "axial strain rate; 0 = from the inertial number"),
        n("local_damping", "-", 0.05, -1.0, 0.99,
          "local damping relative to the affine field in the loading; -1 = the specimen's"),
        n("stiffness_scale", "-", 1.0, 1e-5, 1.0,
          "contact stiffness (particle E and wall kn) x this from the start of the test (a "
          "softer grain compresses to larger strains at a given stress)"),
        n("k0_window", "-", 0.2, 0.01, 1.0,
          "K0 and the constrained modulus over the last this fraction of the loading's strain"),
        n("output_strain_interval", "-", 1e-3, 1e-7, 0.1, "a row at least every this much strain"),
        n("output_stress_ratio", "-", 1.05, 1.0001, 10.0,
          "... and whenever the vertical stress changed by this factor since the last row"),
        n("checkpoint_strain_interval", "-", 5e-4, 1e-7, 1.0, "axial strain between checkpoints"),
        n("stress_tolerance", "-", 0.02, 1e-6, 1.0, "seating: allowed |stress - seat| / seat"),
        n("unbalanced_force_ratio", "-", 5e-3, 1e-7, 1.0,
          "seating and the loading end at rest: below this unbalanced-force ratio"),
        n("max_servo_strain_rate", "1/s", 200.0, 1e-6, 1e9, "seating: cap on the servo speeds"),
        i("stage_max_steps", 300000, 0, 4000000000000,
          "seating, wetting and the rest at the loading end each end after this many steps "
          "(reported; 0 = no limit)"),
        i("chunk", 100, 1, 1000000, "steps between measurements"),
        i("max_steps", 100000000, 1, 4000000000000, "step limit of the whole test"),
    };
}

OedometerParams oedometer_params(const ParamSet& p) {
    OedometerParams o;
    const auto num = [&](const char* key) { return p.number(std::string("oedometer.") + key); };
    const auto integer = [&](const char* key) {
        return p.integer(std::string("oedometer.") + key);
    };
    o.seating_stress = num("seating_stress");
    o.axial_strain_target = num("axial_strain_target");
    o.vertical_stress_target = num("vertical_stress_target");
    o.unload_stress = num("unload_stress");
    o.inertial_number = num("inertial_number");
    o.strain_rate = num("strain_rate");
    o.local_damping = num("local_damping");
    o.stiffness_scale = num("stiffness_scale");
    o.k0_window = num("k0_window");
    o.output_strain_interval = num("output_strain_interval");
    o.output_stress_ratio = num("output_stress_ratio");
    o.checkpoint_strain_interval = num("checkpoint_strain_interval");
    o.stress_tolerance = num("stress_tolerance");
    o.unbalanced_force_ratio = num("unbalanced_force_ratio");
    o.max_servo_strain_rate = num("max_servo_strain_rate");
    o.stage_max_steps = integer("stage_max_steps");
    o.chunk = integer("chunk");
    o.max_steps = integer("max_steps");
    const auto pa = [](double v) { return std::to_string(v) + " Pa"; };
    if (o.vertical_stress_target > 0.0 && o.vertical_stress_target <= o.seating_stress)
        throw InputError(
            "oedometer.vertical_stress_target = " + pa(o.vertical_stress_target) +
            ": expected 0 or above oedometer.seating_stress = " + pa(o.seating_stress));
    if (o.vertical_stress_target > 0.0 && o.unload_stress >= o.vertical_stress_target)
        throw InputError(
            "oedometer.unload_stress = " + pa(o.unload_stress) +
            ": expected below oedometer.vertical_stress_target = " + pa(o.vertical_stress_target));
    return o;
}

const std::vector<OedometerColumn>& oedometer_columns() {
    using R = OedometerRow;
    static const std::vector<OedometerColumn> c = {
        {"branch", &R::branch},
        {"axial_strain", &R::axial_strain},
        {"vertical_stress_Pa", &R::vertical_stress},
        {"top_stress_Pa", &R::top_stress},
        {"bottom_stress_Pa", &R::bottom_stress},
        {"horizontal_stress_Pa", &R::horizontal_stress},
        {"k0", &R::k0},
        {"void_ratio", &R::void_ratio},
        {"contact_vertical_stress_Pa", &R::contact_vertical_stress},
        {"contact_horizontal_stress_Pa", &R::contact_horizontal_stress},
        {"water_vertical_stress_Pa", &R::water_vertical_stress},
        {"water_horizontal_stress_Pa", &R::water_horizontal_stress},
        {"degree_of_saturation", &R::degree_of_saturation},
        {"coordination_number", &R::coordination},
        {"mechanical_coordination_number", &R::mechanical_coordination},
        {"unbalanced_force_ratio", &R::unbalanced_force_ratio},
        {"force_balance_error", &R::force_balance_error},
        {"lateral_strain", &R::lateral_strain},
        {"inertial_number", &R::inertial_number}};
    return c;
}

std::string oedometer_csv_header() {
    std::string h = "step";
    for (const auto& c : oedometer_columns())
        h += std::string(",") + c.name;
    return h + "\n";
}

std::string oedometer_csv_row(const OedometerRow& r) {
    std::string line = std::to_string(r.step);
    char b[32];
    for (const auto& c : oedometer_columns()) {
        std::snprintf(b, sizeof b, ",%.9g", r.*c.field);
        line += b;
    }
    return line + "\n";
}

namespace {

/// Least-squares slope of y(x) over the rows with `use`; NaN with fewer than `min_rows`.
template <class X, class Y, class Use>
double slope(const std::vector<OedometerRow>& rows, X x, Y y, Use use, int min_rows, int* count) {
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const auto& r : rows)
        if (use(r)) {
            n += 1;
            sx += x(r);
            sy += y(r);
            sxx += x(r) * x(r);
            sxy += x(r) * y(r);
        }
    if (count != nullptr)
        *count = static_cast<int>(n);
    const double den = n * sxx - sx * sx;
    return n >= min_rows && den > 0 ? (n * sxy - sx * sy) / den
                                    : std::numeric_limits<double>::quiet_NaN();
}

} // namespace

OedometerFigures oedometer_figures(const std::vector<OedometerRow>& rows, double k0_window,
                                   double virgin_from) {
    OedometerFigures f;
    double e_end = 0.0;
    for (const auto& r : rows)
        if (r.branch == 0.0)
            e_end = std::max(e_end, r.axial_strain);
    const double from = (1.0 - k0_window) * e_end;
    const auto window = [&](const OedometerRow& r) {
        return r.branch == 0.0 && r.axial_strain >= from - 1e-12;
    };
    double sum = 0.0;
    for (const auto& r : rows)
        if (window(r)) {
            sum += r.k0;
            ++f.k0_rows;
        }
    f.k0 = f.k0_rows > 0 ? sum / f.k0_rows : 0.0;
    const auto ea = [](const OedometerRow& r) { return r.axial_strain; };
    const auto sv = [](const OedometerRow& r) { return r.vertical_stress; };
    const auto log_sv = [](const OedometerRow& r) { return std::log10(r.vertical_stress); };
    const auto e = [](const OedometerRow& r) { return r.void_ratio; };
    f.constrained_modulus = slope(rows, ea, sv, window, 2, nullptr);
    f.compression_index = -slope(
        rows, log_sv, e,
        [&](const OedometerRow& r) { return r.branch == 0.0 && r.vertical_stress > virgin_from; },
        3, &f.virgin_rows);
    f.swelling_index = -slope(
        rows, log_sv, e,
        [](const OedometerRow& r) { return r.branch == 2.0 && r.vertical_stress > 0.0; }, 2,
        nullptr);
    return f;
}

namespace {

constexpr const char* checkpoint_name = "oedometer.checkpoint";
constexpr std::uint32_t state_version = 1;
constexpr double eps = 1e-12; ///< strain tolerance of the schedules
enum Phase : std::int64_t { loading = 0, holding = 1, unloading = 2, finished = 3 };

/// The test's state beside the System, saved inside its checkpoint.
struct OedometerState {
    double h0 = 0, v0 = 0, r0 = 0, solid_volume = 0, d50 = 0, density = 0, strain_rate = 0;
    double virgin_from = 0, next_output = 0, next_checkpoint = 0, seat_reached = 0, seat_ufr = 0;
    double hold_reached = 0, hold_ufr = 0;
    std::int64_t phase = loading, seating_steps = 0, loading_start_step = 0, hold_start_step = 0;
    std::vector<OedometerRow> rows;
    std::string water;

    template <class Self> static auto fields(Self& s) {
        return std::array{
            &s.h0,           &s.v0,          &s.r0,           &s.solid_volume, &s.d50,
            &s.density,      &s.strain_rate, &s.virgin_from,  &s.next_output,  &s.next_checkpoint,
            &s.seat_reached, &s.seat_ufr,    &s.hold_reached, &s.hold_ufr};
    }
    std::string save() const {
        std::string b;
        put_bytes(b, state_version);
        for (const double* v : fields(*this))
            put_bytes(b, *v);
        for (std::int64_t v : {phase, seating_steps, loading_start_step, hold_start_step})
            put_bytes(b, v);
        put_bytes(b, static_cast<std::uint64_t>(rows.size()));
        for (const auto& r : rows)
            put_bytes(b, r);
        put_string(b, water);
        return b;
    }
    void load(const std::string& b) {
        std::size_t at = 0;
        const char* w = checkpoint_name;
        if (b.empty() || get_bytes<std::uint32_t>(b, at, w) != state_version)
            throw InputError(std::string(w) + ": no oedometer state of version " +
                             std::to_string(state_version) + "; remove it to restart the test");
        for (double* v : fields(*this))
            *v = get_bytes<double>(b, at, w);
        for (std::int64_t* v : {&phase, &seating_steps, &loading_start_step, &hold_start_step})
            *v = get_bytes<std::int64_t>(b, at, w);
        rows.resize(get_bytes<std::uint64_t>(b, at, w));
        for (auto& r : rows)
            r = get_bytes<OedometerRow>(b, at, w);
        water = get_string(b, at, w);
    }
};

class Oedometer {
  public:
    Oedometer(const OedometerParams& p, const OedometerRun& run, WaterCoupling* water)
        : p_(p), run_(run), water_(water) {}

    io::JsonObject execute() {
        Timer timer;
        const bool resume = std::filesystem::exists(run_.out_dir / checkpoint_name);
        io::ensure_directory(run_.out_dir);
        if (!run_.case_toml.empty())
            io::write_text_file(run_.out_dir / "run.toml", run_.case_toml);
        if (resume) {
            restore();
        } else {
            io::load_checkpoint(run_.specimen_dir / "specimen.checkpoint", s_);
            scale_contact_stiffness(s_, p_.stiffness_scale); // (a resume loads the scaled one)
            seat();
            checkpoint();
        }
        try {
            if (st_.phase == loading)
                move(false);
            if (st_.phase == holding)
                hold();
            if (st_.phase == unloading)
                move(true);
        } catch (const Interrupted&) {
            checkpoint(); // between two chunks: a restart point like the periodic ones
            throw;
        }
        checkpoint();
        return summary(timer.seconds());
    }

  private:
    double axial_strain() const { return (st_.h0 - boundary_.height(s_)) / st_.h0; }
    double vertical_stress() const {
        return 0.5 * (s_.planes[SpecimenBoundary::bottom].stress() +
                      s_.planes[SpecimenBoundary::top].stress());
    }

    void seat() {
        s_.integrator.gravity = Vec3::Zero();
        st_.solid_volume = solid_volume_of(s_.particles);
        st_.d50 = d50_of(s_.particles);
        st_.density = grain_density_of(s_.particles);
        boundary_ = SpecimenBoundary::rigid(s_);
        // The virgin range starts above the largest stress the specimen carried: its
        // preparation's (the platens' servo target in the checkpoint) or the seating stress.
        const auto& prepared = s_.planes[SpecimenBoundary::top];
        st_.virgin_from = std::max(p_.seating_stress, prepared.control == dem::WallControl::servo
                                                          ? prepared.servo.target_stress
                                                          : 0.0);
        EquilibriumTarget t;
        t.axial_stress = t.lateral_stress = p_.seating_stress;
        t.stress_tolerance = p_.stress_tolerance * p_.seating_stress;
        t.unbalanced_force_ratio = p_.unbalanced_force_ratio;
        t.max_strain_rate = p_.max_servo_strain_rate;
        t.max_stage_steps = p_.stage_max_steps;
        Progress progress("seating", run_.quiet);
        const auto observe = [&](const dem::System& s, const EquilibriumReport& r) {
            progress.update(std::min(1.0, p_.unbalanced_force_ratio / r.unbalanced_force_ratio),
                            "sv=" + std::to_string(r.axial_stress / 1e3) +
                                " sh=" + std::to_string(r.lateral_stress / 1e3) +
                                " kPa ufr=" + std::to_string(r.unbalanced_force_ratio) + " step " +
                                std::to_string(s.step_count));
        };
        const std::int64_t start = s_.step_count;
        EquilibriumReport eq = servo_to_equilibrium(s_, boundary_, t, p_.chunk, p_.max_steps,
                                                    "oedometer seating", observe);
        if (water_) {
            water_->attach(s_);
            const auto follow = [&](dem::System& s) { water_->after_chunk(s, 0.0); };
            eq = servo_to_equilibrium(s_, boundary_, t, p_.chunk, p_.max_steps, "oedometer wetting",
                                      observe, follow);
        }
        progress.finish(std::string(eq.reached ? "equilibrium" : "NOT in equilibrium") +
                        " at step " + std::to_string(s_.step_count));
        st_.seat_reached = eq.reached ? 1.0 : 0.0;
        st_.seat_ufr = eq.unbalanced_force_ratio;
        st_.seating_steps = s_.step_count - start;
        st_.loading_start_step = s_.step_count;
        st_.h0 = boundary_.height(s_);
        st_.v0 = boundary_.volume(s_);
        st_.r0 = s_.cylinders[0].radius;
        st_.strain_rate = p_.strain_rate > 0.0
                              ? p_.strain_rate
                              : p_.inertial_number /
                                    (st_.d50 * std::sqrt(st_.density * s_.integrator.density_scale /
                                                         p_.seating_stress));
        if (p_.local_damping >= 0.0)
            s_.integrator.local_damping = p_.local_damping;
        st_.rows.push_back(measure(0.0));
        st_.next_output = st_.next_checkpoint = 0.0;
        advance(st_.next_output, p_.output_strain_interval, false);
        advance(st_.next_checkpoint, p_.checkpoint_strain_interval, false);
    }

    /// Move a schedule's next strain past the current one (down when unloading).
    void advance(double& next, double interval, bool up) const {
        const double ea = axial_strain();
        if (up)
            while (next >= ea - eps)
                next -= interval;
        else
            while (next <= ea + eps)
                next += interval;
    }

    /// Walls: the mould and the bottom platen fixed, the top platen at `speed` (down positive),
    /// local damping relative to the affine field of that motion.
    void drive(double speed) {
        auto& c = s_.cylinders[0];
        c.control = dem::WallControl::velocity;
        c.radial_velocity = c.servo_feed_velocity = 0.0;
        auto& bottom = s_.planes[SpecimenBoundary::bottom];
        bottom.control = dem::WallControl::velocity;
        bottom.velocity = Vec3::Zero();
        auto& top = s_.planes[SpecimenBoundary::top];
        top.control = dem::WallControl::velocity;
        top.velocity = Vec3(0, 0, -speed);
        const double h = boundary_.height(s_);
        s_.integrator.damping_strain_rate = Vec3(0, 0, h > 0 ? -speed / h : 0.0);
        s_.integrator.damping_origin = Vec3(c.cx, c.cy, bottom.point.z());
    }

    /// Loading (down) to the strain or stress target, or unloading (up) to the unload stress.
    void move(bool up) {
        Progress progress(up ? "unloading" : "loading", run_.quiet);
        const double speed = st_.strain_rate * st_.h0;
        for (bool done = false; !done;) {
            std::int64_t n = p_.chunk;
            const double left =
                (p_.axial_strain_target - axial_strain()) / (st_.strain_rate * s_.dt);
            if (!up && left < static_cast<double>(n)) // end on the strain target
                n = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(left)));
            drive(up ? -speed : speed);
            s_.run(n);
            boundary_.after_chunk(s_);
            const double ea = axial_strain(), sv = vertical_stress();
            if (water_)
                water_->after_chunk(s_, ea);
            done = up ? sv <= p_.unload_stress || ea <= eps
                      : ea >= p_.axial_strain_target - eps ||
                            (p_.vertical_stress_target > 0 && sv >= p_.vertical_stress_target);
            const double last = st_.rows.back().vertical_stress, ratio = p_.output_stress_ratio;
            if (done || (up ? ea <= st_.next_output + eps || sv <= last / ratio
                            : ea >= st_.next_output - eps || sv >= last * ratio)) {
                st_.rows.push_back(measure(up ? 2.0 : 0.0));
                advance(st_.next_output, p_.output_strain_interval, up);
                write_csv();
                progress.update(up ? 1.0 - sv / st_.rows[0].vertical_stress
                                   : ea / p_.axial_strain_target,
                                "ea=" + std::to_string(ea) + " sv=" + std::to_string(sv / 1e3) +
                                    " kPa K0=" + std::to_string(st_.rows.back().k0));
            }
            if (done) {
                st_.phase = up ? finished : holding;
                st_.hold_start_step = s_.step_count;
            }
            if (done || (up ? ea <= st_.next_checkpoint + eps : ea >= st_.next_checkpoint - eps)) {
                advance(st_.next_checkpoint, p_.checkpoint_strain_interval, up);
                checkpoint();
            }
            check_step_budget(s_, p_.max_steps, "oedometer", "axial strain " + std::to_string(ea));
            if (!done)
                throw_if_stopped(std::string("oedometer, ") + (up ? "unloading" : "loading") +
                                 " at axial strain " + std::to_string(ea) +
                                 " (checkpoint written)");
        }
        progress.finish("axial strain " + std::to_string(axial_strain()));
    }

    /// The loading end at rest: the platen held until the unbalanced-force ratio is low.
    void hold() {
        drive(0.0);
        Progress progress("rest at the loading end", run_.quiet);
        double ufr = 1.0;
        run_chunks(s_, boundary_, p_.chunk, p_.max_steps,
                   "oedometer, rest at the loading end (checkpoint written)", [&](dem::System& s) {
                       if (water_)
                           water_->after_chunk(s, axial_strain());
                       ufr = dem::unbalanced_force_ratio(s);
                       progress.update(std::min(1.0, p_.unbalanced_force_ratio / ufr),
                                       "ufr=" + std::to_string(ufr));
                       return ufr < p_.unbalanced_force_ratio ||
                              (p_.stage_max_steps > 0 &&
                               s.step_count - st_.hold_start_step >= p_.stage_max_steps);
                   });
        st_.hold_reached = ufr < p_.unbalanced_force_ratio ? 1.0 : 0.0;
        st_.hold_ufr = ufr;
        progress.finish(std::string(st_.hold_reached > 0 ? "at rest" : "NOT at rest") + ", ufr " +
                        std::to_string(ufr));
        st_.rows.push_back(measure(1.0));
        write_csv();
        st_.phase = p_.unload_stress > 0.0 ? unloading : finished;
        st_.next_output = st_.next_checkpoint = axial_strain();
        advance(st_.next_output, p_.output_strain_interval, true);
        advance(st_.next_checkpoint, p_.checkpoint_strain_interval, true);
        checkpoint();
    }

    OedometerRow measure(double branch) {
        boundary_.update_areas(s_);
        OedometerRow r;
        const auto& top = s_.planes[SpecimenBoundary::top];
        const auto& bottom = s_.planes[SpecimenBoundary::bottom];
        const auto& mould = s_.cylinders[0];
        const double v = boundary_.volume(s_);
        r.step = s_.step_count;
        r.branch = branch;
        r.axial_strain = axial_strain();
        r.top_stress = top.stress();
        r.bottom_stress = bottom.stress();
        r.vertical_stress = vertical_stress();
        r.horizontal_stress = boundary_.lateral_stress(s_); // the mould's forces on the particles
        r.k0 = r.vertical_stress > 0.0 ? r.horizontal_stress / r.vertical_stress : 0.0;
        r.void_ratio = v / st_.solid_volume - 1.0;
        const StressSplit split = split_stress(s_, v, water_);
        r.contact_vertical_stress = split.contact_axial;
        r.contact_horizontal_stress = split.contact_radial;
        r.water_vertical_stress = split.water_axial;
        r.water_horizontal_stress = split.water_radial;
        r.degree_of_saturation = split.degree_of_saturation;
        const auto cc = dem::count_contacts(s_);
        r.coordination = cc.coordination;
        r.mechanical_coordination = cc.mechanical_coordination;
        r.unbalanced_force_ratio = dem::unbalanced_force_ratio(s_);
        Vec3 total = top.force + bottom.force; // of the particles on the walls
        for (std::size_t c = 0; c < mould.contacts.particle.size(); ++c)
            if (mould.contacts.overlap[c] > 0.0)
                total -= mould.contacts.force[c];
        r.force_balance_error = top.force.norm() > 0 ? total.norm() / top.force.norm() : 0.0;
        r.lateral_strain = (st_.r0 - mould.radius) / st_.r0;
        r.inertial_number = st_.strain_rate * st_.d50 *
                            std::sqrt(st_.density * s_.integrator.density_scale /
                                      std::max(r.vertical_stress, 1e-30));
        return r;
    }

    void write_csv() const {
        std::string text = oedometer_csv_header();
        for (const auto& r : st_.rows)
            text += oedometer_csv_row(r);
        io::write_text_file(run_.out_dir / "oedometer.csv", text);
    }

    void checkpoint() {
        if (water_)
            st_.water = water_->save_state();
        io::save_checkpoint(run_.out_dir / checkpoint_name, s_, st_.save());
    }

    void restore() {
        std::string state;
        io::load_checkpoint(run_.out_dir / checkpoint_name, s_, &state);
        st_.load(state);
        resumed_from_step_ = s_.step_count;
        if (!run_.quiet)
            std::fprintf(stderr, "oedometer: resuming from %s at step %lld\n",
                         (run_.out_dir / checkpoint_name).string().c_str(),
                         static_cast<long long>(s_.step_count));
        if (water_)
            water_->load_state(st_.water, s_);
        boundary_ = SpecimenBoundary::rigid(s_);
        boundary_.update_areas(s_);
    }

    io::JsonObject summary(double seconds) const {
        const OedometerFigures f = oedometer_figures(st_.rows, p_.k0_window, st_.virgin_from);
        const auto number_or_null = [](io::JsonObject& j, const char* key, double v) {
            if (std::isfinite(v))
                j.add(key, v);
            else
                j.add_null(key);
        };
        const OedometerRow* end = nullptr;
        for (const auto& r : st_.rows)
            if (r.branch == 1.0)
                end = &r;
        io::JsonObject j, seat, at_end;
        seat.add("stress_Pa", p_.seating_stress)
            .add("void_ratio", st_.rows.front().void_ratio)
            .add("vertical_stress_Pa", st_.rows.front().vertical_stress)
            .add("horizontal_stress_Pa", st_.rows.front().horizontal_stress)
            .add("equilibrium_reached", st_.seat_reached > 0.5)
            .add("unbalanced_force_ratio", st_.seat_ufr)
            .add("steps", st_.seating_steps);
        if (end != nullptr) {
            at_end.add("axial_strain", end->axial_strain)
                .add("vertical_stress_Pa", end->vertical_stress)
                .add("horizontal_stress_Pa", end->horizontal_stress)
                .add("contact_horizontal_stress_Pa", end->contact_horizontal_stress)
                .add("k0", end->k0)
                .add("void_ratio", end->void_ratio)
                .add("equilibrium_reached", st_.hold_reached > 0.5)
                .add("unbalanced_force_ratio", st_.hold_ufr)
                .add("force_balance_error", end->force_balance_error)
                .add("lateral_strain", end->lateral_strain);
            number_or_null(at_end, "water_vertical_share",
                           water_ ? end->water_vertical_stress / end->vertical_stress : NAN);
        }
        number_or_null(j, "suction_Pa", run_.has_suction ? run_.suction : NAN);
        if (resumed_from_step_ >= 0)
            j.add("resumed_from_step", resumed_from_step_);
        else
            j.add_null("resumed_from_step");
        j.add("seating", seat).add("loading_end", at_end).add("k0", f.k0);
        j.add("k0_window", p_.k0_window).add("k0_rows", f.k0_rows);
        number_or_null(j, "constrained_modulus_Pa", f.constrained_modulus);
        number_or_null(j, "compression_index", f.compression_index);
        j.add("virgin_from_stress_Pa", st_.virgin_from).add("virgin_rows", f.virgin_rows);
        number_or_null(j, "swelling_index", f.swelling_index);
        j.add("final_void_ratio", st_.rows.back().void_ratio)
            .add("strain_rate_per_s", st_.strain_rate)
            .add("inertial_number",
                 p_.strain_rate > 0 ? st_.rows.front().inertial_number : p_.inertial_number)
            .add("local_damping", s_.integrator.local_damping)
            .add("stiffness_scale", p_.stiffness_scale)
            .add("d50_m", st_.d50)
            .add("timestep_s", s_.dt)
            .add("steps", s_.step_count - st_.loading_start_step + st_.seating_steps)
            .add("wall_seconds", seconds)
            .add("threads", run_.threads)
            .add("pair_kernel", dem::pair_kernel_name(dem::active_pair_kernel()))
            .add("particles", s_.particles.size());
        if (water_) {
            io::JsonObject w;
            water_->report(w);
            j.add("water", w);
        }
        io::write_text_file(run_.out_dir / "summary.json", j.pretty() + "\n");
        return j;
    }

    const OedometerParams& p_;
    const OedometerRun& run_;
    WaterCoupling* water_;
    dem::System s_;
    SpecimenBoundary boundary_;
    OedometerState st_;
    std::int64_t resumed_from_step_ = -1;
};

} // namespace

void check_oedometer(const OedometerParams& p, const OedometerRun& run) {
    const dem::System s = read_prepared_specimen(run.specimen_dir);
    const SpecimenBoundary b = SpecimenBoundary::rigid(s);
    if (b.lateral() != LateralBoundary::mould)
        throw InputError("--specimen " + run.specimen_dir.string() +
                         ": a box specimen; the oedometer needs a cylindrical mould "
                         "(specimen.mould = \"cylinder\")");
    const double limit = largest_axial_strain(s);
    if (p.axial_strain_target > limit)
        throw InputError(
            "oedometer.axial_strain_target = " + std::to_string(p.axial_strain_target) +
            ": expected <= " + std::to_string(limit) +
            " (the specimen must stay above 5 largest diameters high)");
}

io::JsonObject run_oedometer(const OedometerParams& p, const OedometerRun& run,
                             WaterCoupling* water) {
    check_oedometer(p, run);
    Oedometer t(p, run, water);
    return t.execute();
}

} // namespace dempnm::lab
