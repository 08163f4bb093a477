// write_study_outputs: the tables (one per figure), summary.json, timings.json and report.html.
#include "dempnm/io/atomic_file.hpp"
#include "dempnm/io/json.hpp"
#include "dempnm/lab/study.hpp"
#include "dempnm/lab/study/study_detail.hpp"

#include <algorithm>
#include <cmath>

namespace dempnm::lab {
using namespace study_detail;
namespace {

bool used_in_fit(const StudyAnalysis& a, std::size_t i) {
    return std::find(a.fit.used.begin(), a.fit.used.end(), i) != a.fit.used.end();
}

std::string strength_suction_csv(const std::vector<StudyTest>& tests) {
    std::string out = "suction_Pa,degree_of_saturation,peak_deviator_stress_Pa,"
                      "critical_deviator_stress_Pa,peak_axial_strain,peak_friction_angle_deg,"
                      "critical_friction_angle_deg,critical_void_ratio,max_dilatancy,"
                      "consolidation_capillary_radial_stress_Pa,consolidation_mean_beta,"
                      "suction_times_mean_beta_Pa,deviator_stress_noise_Pa\n";
    for (const auto& t : tests) {
        const auto& f = t.figures;
        out += num(t.suction) + "," + num(f.degree_of_saturation) + "," +
               num(f.peak_deviator_stress) + "," + num(f.critical_deviator_stress) + "," +
               num(t.peak_axial_strain) + "," + num(t.peak_friction_angle_deg) + "," +
               num(t.critical_friction_angle_deg) + "," + num(t.critical_void_ratio) + "," +
               num(t.max_dilatancy) + "," + num(t.consolidation_capillary_radial_stress) + "," +
               num(t.consolidation_mean_beta) + "," + num(t.suction * t.consolidation_mean_beta) +
               "," + num(t.deviator_stress_noise) + "\n";
    }
    return out;
}

std::string chi_saturation_csv(const std::vector<StudyTest>& tests, const StudyAnalysis& a) {
    std::string out = "suction_Pa,degree_of_saturation,chi_consolidation,chi_peak,chi_critical,"
                      "chi_strength\n";
    for (std::size_t i = 0; i < tests.size(); ++i)
        out += num(tests[i].suction) + "," + num(tests[i].figures.degree_of_saturation) + "," +
               num(a.chi_consolidation[i]) + "," + num(a.chi_peak[i]) + "," +
               num(a.chi_critical[i]) + "," + num(a.chi_strength[i]) + "\n";
    return out;
}

std::string chi_fit_csv(const std::vector<StudyTest>& tests, const StudyAnalysis& a) {
    const double s_e = a.air_entry_suction;
    std::string out = "suction_Pa,air_entry_ratio,chi_strength,used_in_fit,chi_fit,"
                      "chi_khalili_0.55\n";
    for (std::size_t i = 0; i < tests.size(); ++i) {
        const double s = tests[i].suction;
        if (s > 0.0)
            out += num(s) + "," + num(s_e / s) + "," + num(a.chi_strength[i]) + "," +
                   (used_in_fit(a, i) ? "1" : "0") + "," +
                   num(a.fit.ok ? std::pow(s_e / s, a.fit.omega) : nan) + "," +
                   num(khalili_chi(s, s_e)) + "\n";
    }
    return out;
}

std::string triaxial_curves_csv(const std::vector<StudyTest>& tests) {
    std::string out = "suction_Pa,axial_strain,volumetric_strain,deviator_stress_Pa,"
                      "degree_of_saturation\n";
    for (const auto& t : tests)
        for (const auto& p : t.curve)
            out += num(t.suction) + "," + num(p.axial_strain) + "," + num(p.volumetric_strain) +
                   "," + num(p.deviator_stress) + "," + num(p.degree_of_saturation) + "\n";
    return out;
}

std::string sensitivity_figures_csv(const std::vector<SensitivityCurve>& curves) {
    std::string out = "variant,description,suction_of_first_max_Pa,"
                      "first_max_capillary_radial_stress_Pa,degree_of_saturation_at_first_max,"
                      "suction_of_max_capillary_radial_stress_Pa,"
                      "max_capillary_radial_stress_Pa,degree_of_saturation_at_max,"
                      "chi_near_saturation,suction_near_saturation_Pa,"
                      "capillary_radial_stress_at_largest_suction_Pa\n";
    for (const auto& v : curves) {
        const auto& f = v.figures;
        out += v.name + "," + v.description + "," + num(f.suction_of_first_max) + "," +
               num(f.first_max_radial_stress) + "," + num(f.saturation_at_first_max) + "," +
               num(f.suction_of_max) + "," + num(f.max_radial_stress) + "," +
               num(f.saturation_at_max) + "," + num(f.chi_near_saturation) + "," +
               num(f.suction_near_saturation) + "," + num(f.radial_stress_at_last) + "\n";
    }
    return out;
}

void write_tables(const std::filesystem::path& dir, const std::vector<StudyTest>& tests,
                  const StudyAnalysis& a, const StudyContext& c) {
    io::ensure_directory(dir / "tables");
    io::write_text_file(dir / "tables/strength_suction.csv", strength_suction_csv(tests));
    io::write_text_file(dir / "tables/fig4_chi_saturation.csv", chi_saturation_csv(tests, a));
    io::write_text_file(dir / "tables/fig5_chi_fit.csv", chi_fit_csv(tests, a));
    io::write_text_file(dir / "tables/fig2_fig3_triaxial_curves.csv", triaxial_curves_csv(tests));
    if (!c.sensitivity.empty()) {
        io::write_text_file(dir / "tables/capillary_sensitivity.csv",
                            sensitivity_figures_csv(c.sensitivity));
        io::write_text_file(dir / "tables/capillary_sensitivity_curves.csv",
                            sensitivity_rows(c.sensitivity));
    }
}

ShearSettings shear_settings(const std::vector<StudyTest>& tests) {
    ShearSettings s;
    for (const auto& t : tests) {
        s.preset = s.preset.empty() || s.preset == t.preset ? t.preset : "mixed";
        s.reference = s.reference.empty() || s.reference == t.damping_reference
                          ? t.damping_reference
                          : "mixed";
        s.alpha =
            &t == &tests.front() || s.alpha == t.shear_local_damping ? t.shear_local_damping : nan;
        if (!t.water_model.empty())
            s.water_model =
                s.water_model == "none" || s.water_model == t.water_model ? t.water_model : "mixed";
    }
    return s;
}

io::JsonObject fit_json(const std::vector<StudyTest>& tests, const StudyAnalysis& a) {
    std::vector<double> used;
    for (auto i : a.fit.used)
        used.push_back(tests[i].suction);
    io::JsonObject fit;
    fit.add("ok", a.fit.ok)
        .add("omega", a.fit.ok ? a.fit.omega : nan)
        .add("omega_std_error", a.fit.ok ? a.fit.omega_std_error : nan)
        .add("r2", a.fit.ok ? a.fit.r2 : nan)
        .add("min_suction_Pa", a.fit.min_suction)
        .add("max_suction_Pa", a.fit.max_suction)
        .add("range_detected", a.fit.range_detected)
        .add("suctions_used_Pa", used)
        .add("note", a.fit.note)
        .add("khalili_khabbaz_omega", 0.55);
    return fit;
}

io::JsonObject sensitivity_json(const std::vector<SensitivityCurve>& curves) {
    io::JsonObject sens;
    for (const auto& v : curves) {
        io::JsonObject o;
        o.add("description", v.description)
            .add("suction_of_first_max_Pa", v.figures.suction_of_first_max)
            .add("first_max_capillary_radial_stress_Pa", v.figures.first_max_radial_stress)
            .add("degree_of_saturation_at_first_max", v.figures.saturation_at_first_max)
            .add("suction_of_max_capillary_radial_stress_Pa", v.figures.suction_of_max)
            .add("max_capillary_radial_stress_Pa", v.figures.max_radial_stress)
            .add("degree_of_saturation_at_max", v.figures.saturation_at_max)
            .add("chi_near_saturation", v.figures.chi_near_saturation)
            .add("suction_near_saturation_Pa", v.figures.suction_near_saturation);
        sens.add(v.name, o);
    }
    return sens;
}

/// The list of tests, one JSON object a line (JsonObject has no arrays of objects).
std::string tests_json(const std::vector<StudyTest>& tests, const StudyAnalysis& a) {
    std::string out = "[";
    for (std::size_t i = 0; i < tests.size(); ++i) {
        const auto& t = tests[i];
        io::JsonObject o;
        o.add("suction_Pa", t.suction)
            .add("folder", t.folder)
            .add("degree_of_saturation", t.figures.degree_of_saturation)
            .add("chi_consolidation", a.chi_consolidation[i])
            .add("chi_peak", a.chi_peak[i])
            .add("chi_critical", a.chi_critical[i])
            .add("chi_strength", a.chi_strength[i])
            .add("peak_deviator_stress_Pa", t.figures.peak_deviator_stress)
            .add("critical_deviator_stress_Pa", t.figures.critical_deviator_stress)
            .add("peak_axial_strain", t.peak_axial_strain)
            .add("peak_friction_angle_deg", t.peak_friction_angle_deg)
            .add("critical_void_ratio", t.critical_void_ratio)
            .add("consolidation_mean_beta", t.consolidation_mean_beta)
            .add("deviator_stress_noise_Pa", t.deviator_stress_noise)
            .add("consolidation_equilibrium_reached", t.consolidation_equilibrium)
            .add("steps", t.steps);
        out += (i ? ",\n    " : "\n    ") + o.line();
    }
    out += tests.empty() ? "]" : "\n  ]";
    return out;
}

/// summary.json: stable names.
std::string summary_json(const std::vector<StudyTest>& tests, const StudyAnalysis& a,
                         const StudyContext& c, const ShearSettings& shear) {
    io::JsonObject j;
    j.add("command", "study")
        .add("triaxial_preset", shear.preset.empty() ? "none" : shear.preset)
        .add("shear_local_damping", shear.alpha)
        .add("damping_reference", shear.reference.empty() ? "none" : shear.reference)
        .add("water_model", shear.water_model)
        .add("triaxial_stand_in", c.stand_in)
        .add("specimen", c.specimen_dir)
        .add("net_confining_stress_Pa", a.net_confining_stress)
        .add("air_entry_suction_Pa", a.air_entry_suction)
        .add("air_entry_definition", "tangent construction on the primary drainage curve")
        .add("residual_suction_Pa", c.residual_suction)
        .add("saturated_friction_angle_deg", a.saturated_friction_angle * 180.0 / M_PI)
        .add("flow_factor", a.flow_factor)
        .add("suction_of_max_peak_strength_Pa", a.suction_of_max_peak_strength)
        .add("max_peak_deviator_stress_Pa", a.max_peak_strength)
        .add("tests_without_consolidation_equilibrium",
             static_cast<std::size_t>(
                 std::count_if(tests.begin(), tests.end(),
                               [](const StudyTest& t) { return !t.consolidation_equilibrium; })));
    j.add("chi_fit", fit_json(tests, a));
    if (!c.sensitivity.empty())
        j.add("capillary_estimate", sensitivity_json(c.sensitivity));
    std::string text = j.pretty();
    // Splice the missing suctions and the test list in before the closing brace.
    const auto close = text.rfind('}');
    text = text.substr(0, close);
    while (!text.empty() && (text.back() == '\n' || text.back() == ' '))
        text.pop_back();
    text += ",\n  \"missing_suctions_Pa\": [";
    for (std::size_t i = 0; i < c.missing_suctions.size(); ++i)
        text += (i ? ", " : "") + io::json_number(c.missing_suctions[i]);
    text += "],\n  \"tests\": " + tests_json(tests, a) + "\n}\n";
    return text;
}

std::string timings_json(const std::vector<StudyTest>& tests) {
    io::JsonObject timings;
    double total = 0.0;
    for (const auto& t : tests) {
        timings.add(t.folder + "_wall_seconds", t.wall_seconds);
        total += std::isfinite(t.wall_seconds) ? t.wall_seconds : 0.0;
    }
    timings.add("tests_wall_seconds_sum", total);
    return timings.pretty() + "\n";
}

} // namespace

void write_study_outputs(const std::filesystem::path& dir, const std::vector<StudyTest>& tests,
                         const StudyAnalysis& a, const StudyContext& c) {
    write_tables(dir, tests, a, c);
    const ShearSettings shear = shear_settings(tests);
    io::write_text_file(dir / "summary.json", summary_json(tests, a, c, shear));
    io::write_text_file(dir / "timings.json", timings_json(tests));
    io::write_text_file(dir / "report.html", report_html(tests, a, c, shear));
}

} // namespace dempnm::lab
