// dempnm study [case.toml] --out DIR [--specimen DIR] [--jobs N] [--threads T] [--plan|--collect]:
// the paper's whole programme from one case file (issue 11):
//   DIR/specimen/   the prepared specimen (or --specimen DIR: one prepared before)
//   DIR/swrc/       its SWRC: primary drainage and main wetting
//   DIR/tests/sNNNkPa/  one suction-controlled triaxial test per suction, each a child process
//                   `dempnm triaxial tests/triaxial.toml --specimen ... --suction S --out ...`
//   DIR/summary.json, tables/*.csv, plots/*.png, report.html: χ, the fit, the figures.
// Tests run as separate processes (--jobs at a time, each with its own threads): they are
// independent, so the results do not depend on --jobs. A rerun keeps the finished tests (complete
// summary.json) and restarts the others, which resume from their own checkpoints.
#include "case_util.hpp"
#include "commands.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/core/interrupt.hpp"
#include "dempnm/core/progress.hpp"
#include "dempnm/core/timer.hpp"
#include "dempnm/coupling/coupling_parameters.hpp"
#include "dempnm/io/atomic_file.hpp"
#include "dempnm/io/checkpoint.hpp"
#include "dempnm/io/config.hpp"
#include "dempnm/io/dem_output.hpp"
#include "dempnm/io/json_read.hpp"
#include "dempnm/io/packing_csv.hpp"
#include "dempnm/lab/cluster_plan.hpp"
#include "dempnm/lab/study.hpp"
#include "dempnm/lab/swrc.hpp"
#include "dempnm/lab/triaxial.hpp"
#include "process.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

namespace dempnm::app {
namespace {

struct StudyOptions {
    std::string command = "study"; ///< "study", or "run" (the study on the demonstration case)
    std::string case_path;
    std::int64_t particles = 0;
    bool particles_given = false;
    std::vector<std::string> sets;
    std::string out, specimen;
    int jobs = 0, threads = 0;
    bool plan = false, collect = false, quiet = false, check = false;
};

std::string read_text(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string number_arg(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

/// The triaxial command's schema, empty while the command does not exist in this build.
std::vector<ParamSpec> triaxial_schema() {
    const auto names = case_commands();
    if (std::find(names.begin(), names.end(), "triaxial") == names.end())
        return {};
    return case_schema("triaxial");
}

/// The SWRC keys the study sets from the specimen itself.
bool set_from_specimen(const std::string& key) {
    return key == "packing.file" || key == "specimen.box" || key == "specimen.cylinder" ||
           key == "specimen.axis";
}

/// `to` (a command's schema) takes every key that `from` has under `prefix` + key.
void copy_matching(const ParamSet& from, const std::string& prefix, ParamSet& to, bool only_set) {
    for (const auto& spec : to.schema()) {
        const std::string key = prefix + spec.key;
        if (!from.has(key) || (only_set && !from.is_set(key)))
            continue;
        to.copy_from(from, key, spec.key, "study");
    }
}

/// A specimen folder made by `dempnm prepare` (or a study): its files exist and its checkpoint
/// reads with this version. Returns the specimen's state.
dem::System check_specimen(const std::filesystem::path& dir) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec))
        throw InputError("--specimen " + dir.string() +
                         ": not a folder, expected a `dempnm "
                         "prepare` run folder");
    for (const char* f : {"specimen.checkpoint", "packing.csv", "summary.json"})
        if (!std::filesystem::exists(dir / f, ec))
            throw InputError("--specimen " + dir.string() + ": no " + f +
                             ", expected a `dempnm prepare` run folder (specimen.checkpoint, "
                             "packing.csv, summary.json)");
    dem::System s;
    io::load_checkpoint(dir / "specimen.checkpoint", s); // throws on another format version
    return s;
}

/// The capillary-stress estimate (lab/capillary_estimate.hpp) of every coupling variant on the
/// specimen, at `points` suctions on [0, the largest test suction] and the tests' suctions. Only
/// the points are kept (write_sensitivity); read_sensitivity derives the figures.
std::vector<lab::SensitivityCurve> run_sensitivity(const dem::System& specimen,
                                                   const coupling::CouplingOptions& base,
                                                   const std::vector<double>& suctions,
                                                   int points) {
    const std::vector<double> grid = lab::estimate_suctions(
        *std::max_element(suctions.begin(), suctions.end()), points, suctions);
    std::vector<lab::SensitivityCurve> out;
    for (const auto& v : lab::coupling_variants(base)) {
        lab::SensitivityCurve c;
        c.name = v.name;
        c.description = v.description;
        c.points = lab::estimate_capillary_stress(specimen, v.options, grid);
        out.push_back(std::move(c));
    }
    return out;
}

struct Test {
    double suction = 0.0;
    std::string name;
    std::filesystem::path dir;
    bool done = false;
    pid_t pid = -1;
    int rc = 0;
    double started = -1.0, duration = 0.0; ///< in this session [s]
};

} // namespace

std::vector<ParamSpec> study_schema() {
    std::vector<ParamSpec> prep = case_schema("prepare");
    std::vector<ParamSpec> sw;
    for (auto spec : lab::swrc_schema()) {
        if (set_from_specimen(spec.key))
            continue;
        if (spec.key == "path.imbibition")
            spec.default_number = 1.0; // the main wetting branch
        if (spec.key == "output.vtk_steps")
            spec.default_number = 0;
        spec.key = "swrc." + spec.key;
        sw.push_back(spec);
    }
    return join_schemas({prep, sw, triaxial_schema(), lab::study_section_schema()});
}

namespace {

/// The command that collects this planned study: the same command, case, overrides and folders
/// as this one, with --collect (absolute paths: a scheduler's job may start elsewhere).
std::vector<std::string> collect_command(const StudyOptions& o, const std::string& exe,
                                         const std::filesystem::path& folder) {
    std::vector<std::string> argv{exe, o.command};
    if (!o.case_path.empty())
        argv.push_back(std::filesystem::absolute(o.case_path).string());
    if (o.particles_given) {
        argv.push_back("--particles");
        argv.push_back(std::to_string(o.particles));
    }
    for (const auto& set : o.sets) {
        argv.push_back("--set");
        argv.push_back(set);
    }
    if (!o.specimen.empty()) {
        argv.push_back("--specimen");
        argv.push_back(std::filesystem::absolute(o.specimen).string());
    }
    for (const std::string& a :
         {std::string("--out"), folder.string(), std::string("--collect"), std::string("--quiet")})
        argv.push_back(a);
    return argv;
}

void run_study(const StudyOptions& o) {
    const std::string& who = o.command;
    if (o.plan && o.collect)
        throw InputError(who + ": --plan and --collect exclude each other");
    ParamSet params = load_case(who, o.case_path, o.sets);
    if (o.particles_given)
        params.set_integer("specimen.particles", o.particles, "--particles");
    // A case file must give every stage its section (print-defaults study writes them all): a file
    // without them is most likely another command's case.
    if (!o.case_path.empty()) {
        const auto sections = io::case_file_sections(o.case_path);
        std::vector<std::string> needed{"swrc", "study"};
        if (o.specimen.empty())
            needed.insert(needed.begin(), "specimen");
        if (!triaxial_schema().empty())
            needed.push_back("triaxial");
        for (const auto& n : needed)
            if (std::find(sections.begin(), sections.end(), n) == sections.end())
                throw InputError(o.case_path + ": no [" + n +
                                 "] section; a study case has one section per stage ([specimen], "
                                 "[swrc], [triaxial], [study]; see 'dempnm print-defaults " +
                                 who + "')");
    }
    const std::vector<double> suctions = lab::study_suctions(params);
    ParamSet prep(case_schema("prepare"));
    copy_matching(params, "", prep, false);
    ParamSet sw(lab::swrc_schema());
    copy_matching(params, "swrc.", sw, false);
    const auto tri_schema = triaxial_schema();
    ParamSet tri(tri_schema);
    copy_matching(params, "", tri, false);
    (void)lab::swrc_settings(sw); // validated before any work
    dem::System given;
    if (!o.specimen.empty()) {
        given = check_specimen(o.specimen);
        lab::TriaxialRun probe; // the strain target against the specimen, its checkpoint
        probe.specimen_dir = o.specimen;
        lab::check_triaxial(lab::triaxial_params(tri), probe);
    } else {
        const lab::SpecimenParams sp = lab::specimen_params(prep);
        if (!sp.grading_curve.empty())
            (void)lab::read_grading_curve(sp.grading_curve);
        (void)lab::triaxial_params(tri);
    }
    const int jobs = o.jobs > 0 ? o.jobs : static_cast<int>(params.integer("study.jobs"));
    const int threads =
        o.threads > 0 ? o.threads : static_cast<int>(params.integer("study.threads_per_test"));
    if (o.check) {
        std::printf("study: the case is valid, %zu test(s) (--check: nothing run)\n",
                    suctions.size());
        return;
    }
    if (o.out.empty())
        throw CLI::RequiredError("--out");
    const std::filesystem::path dir = std::filesystem::absolute(o.out).lexically_normal();
    const std::string tri_case = tri_schema.empty() ? "" : tri.to_toml();
    {
        // A folder that holds the tests of another case is not resumed.
        std::error_code ec;
        const auto old = dir / "tests" / "triaxial.toml";
        if (std::filesystem::exists(old, ec) && read_text(old) != tri_case)
            throw InputError(dir.string() + ": holds triaxial tests of another case (" +
                             old.string() + " differs); give a new --out");
    }
    Timer wall;
    const std::filesystem::path specimen_dir =
        o.specimen.empty() ? dir / "specimen"
                           : std::filesystem::absolute(o.specimen).lexically_normal();
    stop_on_signals(); // a stop between the stages and the tests' chunks
    if (!o.collect) {
        start_run_folder(dir, params, who, threads);
        // 1. The specimen.
        std::error_code ec;
        if (o.specimen.empty() &&
            !(std::filesystem::exists(specimen_dir / "summary.json", ec) &&
              std::filesystem::exists(specimen_dir / "specimen.checkpoint", ec))) {
            if (!o.quiet)
                std::fprintf(stderr, "study: stage 1/3, the specimen\n");
            io::ensure_directory(specimen_dir);
            use_threads(std::max(threads * jobs, 1));
            (void)prepare_in_folder(prep, specimen_dir, threads * jobs, o.quiet);
        } else if (!o.quiet) {
            std::fprintf(stderr, "study: stage 1/3, the specimen: %s (kept)\n",
                         specimen_dir.c_str());
        }
        // 2. Its SWRC.
        if (!std::filesystem::exists(dir / "swrc" / "summary.json", ec)) {
            if (!o.quiet)
                std::fprintf(stderr, "study: stage 2/3, the SWRC\n");
            const dem::System s = check_specimen(specimen_dir);
            set_swrc_specimen(sw, s, specimen_dir / "packing.csv");
            const lab::SwrcSettings settings = lab::swrc_settings(sw);
            const io::Packing packing = io::read_packing_csv(specimen_dir / "packing.csv");
            io::ensure_directory(dir / "swrc");
            const lab::SwrcResult r = lab::run_swrc(packing.centres, packing.radii, settings);
            lab::write_swrc_results(r, settings, sw, dir / "swrc", packing.centres);
        } else if (!o.quiet) {
            std::fprintf(stderr, "study: stage 2/3, the SWRC: kept\n");
        }
        throw_if_stopped(who);
        // 2b. The capillary-stress estimate of the coupling's choices (no DEM run).
        const int points = static_cast<int>(params.integer("study.sensitivity_points"));
        if (points > 0 && !tri_schema.empty() &&
            !std::filesystem::exists(dir / "sensitivity/curves.csv", ec)) {
            if (!o.quiet)
                std::fprintf(stderr, "study: stage 2/3, the capillary-stress estimate of the "
                                     "coupling's choices\n");
            use_threads(std::max(threads * jobs, 1));
            lab::write_sensitivity(dir, run_sensitivity(check_specimen(specimen_dir),
                                                        coupling::coupling_options(tri), suctions,
                                                        points));
        }
    }
    throw_if_stopped(who);
    // 3. The tests.
    io::ensure_directory(dir / "tests");
    const std::filesystem::path case_file = dir / "tests" / "triaxial.toml";
    if (!tri_case.empty() && !o.collect)
        io::write_text_file(case_file, tri_case);
    const char* override_exe = std::getenv("DEMPNM_STUDY_TRIAXIAL"); // tests: a stand-in
    const std::string exe =
        override_exe && *override_exe ? override_exe : executable_path().string();
    std::vector<Test> tests;
    for (double s : suctions) {
        Test t;
        t.suction = s;
        t.name = lab::test_folder_name(s);
        t.dir = dir / "tests" / t.name;
        t.done = lab::test_complete(t.dir);
        tests.push_back(t);
    }
    auto command = [&](const Test& t) {
        std::vector<std::string> argv{exe, "triaxial"};
        if (!tri_case.empty())
            argv.push_back(case_file.string());
        for (const std::string& a :
             {std::string("--specimen"), specimen_dir.string(), std::string("--suction"),
              number_arg(t.suction), std::string("--out"), t.dir.string(), std::string("--threads"),
              std::to_string(threads), std::string("--quiet")})
            argv.push_back(a);
        return argv;
    };
    if (o.plan) {
        lab::ClusterPlan plan;
        plan.folder = std::filesystem::absolute(dir);
        plan.threads_per_test = threads;
        for (const auto& t : tests)
            plan.tests.push_back(command(t));
        plan.collect = collect_command(o, executable_path().string(), plan.folder);
        lab::write_cluster_plan(plan);
        std::printf("study: %zu test command(s) in %s (one per line; run them anywhere that sees "
                    "this folder, then 'dempnm study ... --out %s --collect'); on a Slurm "
                    "cluster: bash %s (a job array, then the collection)\n",
                    tests.size(), (dir / "plan.txt").c_str(), dir.c_str(),
                    (plan.folder / "slurm_submit.sh").c_str());
        return;
    }
    std::vector<std::string> failed;
    if (!o.collect) {
        const double strain_target = tri.has("triaxial.axial_strain_target")
                                         ? tri.number("triaxial.axial_strain_target")
                                         : 0.2;
        std::size_t todo = 0;
        for (const auto& t : tests)
            todo += !t.done;
        if (!o.quiet)
            std::fprintf(stderr,
                         "study: stage 3/3, %zu triaxial test(s) to run (%zu kept), %d at "
                         "a time, %d thread(s) each\n",
                         todo, tests.size() - todo, jobs, threads);
        Progress progress("tests", o.quiet, 10.0);
        std::size_t next = 0, running = 0, finished = 0;
        Timer stage;
        while (true) {
            while (stop_requested() == 0 && running < static_cast<std::size_t>(jobs) &&
                   next < tests.size()) {
                Test& t = tests[next++];
                if (t.done)
                    continue;
                io::ensure_directory(t.dir);
                t.pid = spawn_process(command(t), t.dir / "log.txt");
                t.started = stage.seconds();
                ++running;
            }
            if (running == 0)
                break;
            for (auto& t : tests) {
                if (t.pid < 0)
                    continue;
                if (stop_requested() != 0)
                    ::kill(t.pid, SIGTERM);
                const int rc = wait_process(t.pid, stop_requested() != 0);
                if (rc < 0)
                    continue;
                t.pid = -1;
                t.rc = rc;
                t.duration = stage.seconds() - t.started;
                --running;
                ++finished;
                t.done = rc == 0 && lab::test_complete(t.dir);
                if (!t.done && stop_requested() == 0)
                    failed.push_back(t.name + " (exit " + std::to_string(rc) + ", see " +
                                     (t.dir / "log.txt").string() + ")");
            }
            if (stop_requested() != 0)
                continue;
            // Progress: each test to run counts by the strain it has written (triaxial.csv) or,
            // once a test has finished in this session, by its running time against the mean
            // duration of the finished ones (the consolidation before the shear writes no strain,
            // so until then the estimate is low; "left ~?" until anything is known).
            double work = 0.0, mean = 0.0;
            std::size_t k = 0, timed = 0;
            for (const auto& t : tests)
                if (t.done && t.started >= 0.0) {
                    mean += t.duration;
                    ++timed;
                }
            if (timed > 0)
                mean /= static_cast<double>(timed);
            const double now = stage.seconds();
            for (const auto& t : tests) {
                if (t.pid >= 0) {
                    double f = std::min(1.0, lab::test_axial_strain(t.dir) / strain_target);
                    if (mean > 0.0)
                        f = std::max(f, std::min(0.95, (now - t.started) / mean));
                    work += f;
                } else if (t.started >= 0.0) {
                    work += 1.0; // finished or failed in this session
                }
                k += t.done ? 1 : 0;
            }
            char fig[160];
            std::snprintf(fig, sizeof fig, "test %zu of %zu running, %zu finished",
                          std::min(next, tests.size()), tests.size(), k);
            progress.update(todo > 0 ? work / static_cast<double>(todo) : 1.0, fig);
            std::this_thread::sleep_for(std::chrono::milliseconds(200));
        }
        throw_if_stopped(who); // "study: stopped by signal N; rerun the same command to resume"
        progress.finish(std::to_string(finished) + " test(s) run");
    }
    // 4. The analysis and the outputs.
    std::vector<lab::StudyTest> results;
    lab::StudyContext ctx;
    for (const auto& t : tests) {
        if (lab::test_complete(t.dir))
            results.push_back(lab::read_test(t.dir, t.suction, "tests/" + t.name));
        else
            ctx.missing_suctions.push_back(t.suction);
    }
    auto failures = [&] {
        std::string list;
        for (const auto& f : failed)
            list += "\n  " + f;
        return who + ": " + std::to_string(failed.size()) + " test(s) failed" + list;
    };
    if (results.empty() && !failed.empty())
        throw NumericalError(failures());
    if (results.empty())
        throw InputError(who + ": no finished test in " + (dir / "tests").string() + ": " +
                         std::to_string(tests.size()) + " test(s) not finished" +
                         (o.collect ? " (run the commands of plan.txt first)" : ""));
    const io::JsonValue swrc = io::read_json_file(dir / "swrc" / "summary.json");
    ctx.air_entry_suction = swrc.number_at("drying.air_entry_suction_Pa");
    ctx.residual_suction = swrc.number_at("drying.residual_suction_Pa");
    ctx.case_toml = read_text(dir / "run.toml");
    if (override_exe && *override_exe)
        ctx.stand_in = override_exe;
    ctx.specimen_dir = specimen_dir.string();
    ctx.specimen_summary = read_text(specimen_dir / "summary.json");
    ctx.fit_min = params.number("study.fit_min_suction");
    ctx.fit_max = params.number("study.fit_max_suction");
    ctx.sensitivity = lab::read_sensitivity(dir);
    std::vector<lab::StudyTestFigures> figs;
    for (const auto& r : results)
        figs.push_back(r.figures);
    const lab::StudyAnalysis a = lab::analyse_study(
        figs, results.front().confining_stress, ctx.air_entry_suction, ctx.fit_min, ctx.fit_max);
    lab::write_study_outputs(dir, results, a, ctx);
    if (params.flag("study.plots")) {
        io::ensure_directory(dir / "plots");
        run_plot(who, "plot_study.py", {dir.string()}, o.quiet);
        std::error_code ec;
        if (std::filesystem::exists(specimen_dir / "curves/preparation.csv", ec))
            run_plot(who, "plot_preparation.py",
                     {(specimen_dir / "curves/preparation.csv").string(),
                      (dir / "plots/preparation.png").string()},
                     o.quiet);
    }
    if (!o.quiet) {
        std::fprintf(stderr,
                     "study: s_e = %.3g kPa; largest peak strength %.3g kPa at s = %.3g kPa; "
                     "Ω = %.3g (R² %.3g, %zu tests); report %s (%s)\n",
                     a.air_entry_suction / 1e3, a.max_peak_strength / 1e3,
                     a.suction_of_max_peak_strength / 1e3, a.fit.omega, a.fit.r2, a.fit.used.size(),
                     (dir / "report.html").c_str(),
                     Progress::format_duration(wall.seconds()).c_str());
    }
    if (!failed.empty())
        throw NumericalError(failures() + "\n(the outputs hold the others)");
    if (o.collect && !ctx.missing_suctions.empty())
        throw InputError("study --collect: " + std::to_string(ctx.missing_suctions.size()) +
                         " planned test(s) not finished; the outputs hold the others");
}

/// The options of `study` and `run` (the same command on two default cases).
void add_study_options(CLI::App* cmd, const std::shared_ptr<StudyOptions>& o) {
    cmd->add_option("case", o->case_path,
                    "TOML case file (see 'dempnm print-defaults " + o->command + "')")
        ->check(CLI::ExistingFile);
    add_set_option(cmd, o->sets);
    cmd->add_option("--out", o->out, "study folder (required unless --check)");
    cmd->add_option("--specimen", o->specimen,
                    "use this prepared specimen (a `dempnm prepare` run folder)");
    cmd->add_option("--jobs", o->jobs, "triaxial tests at a time (default study.jobs)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--threads", o->threads,
                    "threads of each test (default study.threads_per_test)")
        ->check(CLI::PositiveNumber);
    cmd->add_flag("--plan", o->plan,
                  "prepare the specimen and the SWRC, write plan.txt (one test command a line) "
                  "and the Slurm job array that runs it (slurm_submit.sh), and stop");
    cmd->add_flag("--collect", o->collect,
                  "assemble the finished tests of a planned study into its outputs");
    cmd->add_flag("--quiet", o->quiet, "no progress output");
    cmd->add_flag("--check", o->check, "validate the case and the command line, run nothing");
    cmd->callback([o, cmd] {
        o->particles_given = o->command == "run" && cmd->count("--particles") > 0;
        run_study(*o);
    });
}

} // namespace

void register_study(CLI::App& app) {
    auto o = std::make_shared<StudyOptions>();
    add_study_options(app.add_subcommand("study",
                                         "The paper's study: specimen, SWRC, a triaxial test per "
                                         "suction, χ and a report"),
                      o);
}

void register_run(CLI::App& app) {
    auto o = std::make_shared<StudyOptions>();
    o->command = "run";
    auto* cmd = app.add_subcommand(
        "run", "The main job: the paper's study (specimen, SWRC, triaxial tests over suction, χ, "
               "report) at a demonstration size");
    cmd->add_option("--particles", o->particles, "number of spheres (default: the demo size)");
    add_study_options(cmd, o);
}

} // namespace dempnm::app
