#include "dempnm/lab/study/pipeline.hpp"

#include "dempnm/core/error.hpp"
#include "dempnm/core/interrupt.hpp"
#include "dempnm/core/progress.hpp"
#include "dempnm/core/timer.hpp"
#include "dempnm/coupling/coupling_parameters.hpp"
#include "dempnm/io/atomic_file.hpp"
#include "dempnm/io/checkpoint.hpp"
#include "dempnm/io/config.hpp"
#include "dempnm/io/json_read.hpp"
#include "dempnm/io/packing_csv.hpp"
#include "dempnm/lab/cluster_plan.hpp"
#include "dempnm/lab/prepare_run.hpp"
#include "dempnm/lab/process.hpp"
#include "dempnm/lab/run_folder.hpp"
#include "dempnm/lab/study.hpp"
#include "dempnm/lab/study/compare.hpp"
#include "dempnm/lab/swrc.hpp"
#include "dempnm/lab/triaxial.hpp"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

namespace dempnm::lab {
namespace {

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

/// `to` (a command's schema) takes every key that `from` has under `prefix` + key.
void copy_matching(const ParamSet& from, const std::string& prefix, ParamSet& to) {
    for (const auto& spec : to.schema()) {
        const std::string key = prefix + spec.key;
        if (from.has(key))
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

/// A case file must give every stage its section (print-defaults study writes them all): a file
/// without them is most likely another command's case.
void check_sections(const StudyRequest& r) {
    const auto sections = io::case_file_sections(r.case_path);
    std::vector<std::string> needed{"swrc", "study", "triaxial"};
    if (r.specimen.empty())
        needed.insert(needed.begin(), "specimen");
    for (const auto& n : needed)
        if (std::find(sections.begin(), sections.end(), n) == sections.end())
            throw InputError(r.case_path + ": no [" + n +
                             "] section; a study case has one section per stage ([specimen], "
                             "[swrc], [triaxial], [study]; see 'dempnm print-defaults " +
                             r.command + "')");
}

/// The water model that study.compare_models runs beside the case's.
std::string other_model(const StudySetup& s) {
    return s.triaxial.text("coupling.model") == "pore_pressure" ? "interfacial_area"
                                                                : "pore_pressure";
}

/// The folders of a study run.
struct Folders {
    std::filesystem::path dir, specimen;
};

Folders folders(const StudyRequest& r) {
    const auto dir = std::filesystem::absolute(r.out).lexically_normal();
    return {dir, r.specimen.empty() ? dir / "specimen"
                                    : std::filesystem::absolute(r.specimen).lexically_normal()};
}

void say(const StudyRequest& r, const std::string& what) {
    if (!r.quiet)
        std::fprintf(stderr, "study: %s\n", what.c_str());
}

/// Stages 1 and 2: the specimen (unless given or kept), its SWRC and the capillary-stress
/// estimate of the coupling's choices, each skipped when its outputs exist.
void run_stages(const StudySetup& s, const Folders& f) {
    const StudyRequest& r = s.request;
    std::error_code ec;
    if (r.specimen.empty() && !(std::filesystem::exists(f.specimen / "summary.json", ec) &&
                                std::filesystem::exists(f.specimen / "specimen.checkpoint", ec))) {
        say(r, "stage 1/3, the specimen");
        io::ensure_directory(f.specimen);
        use_threads(std::max(s.threads * s.jobs, 1));
        (void)prepare_in_folder(s.prepare, f.specimen, s.threads * s.jobs, r.quiet);
    } else {
        say(r, "stage 1/3, the specimen: " + f.specimen.string() + " (kept)");
    }
    if (!std::filesystem::exists(f.dir / "swrc" / "summary.json", ec)) {
        say(r, "stage 2/3, the SWRC");
        ParamSet sw = s.swrc;
        set_swrc_specimen(sw, check_specimen(f.specimen), f.specimen / "packing.csv");
        const SwrcSettings settings = swrc_settings(sw);
        const io::Packing packing = io::read_packing_csv(f.specimen / "packing.csv");
        io::ensure_directory(f.dir / "swrc");
        const SwrcResult result = run_swrc(packing.centres, packing.radii, settings);
        write_swrc_results(result, settings, sw, f.dir / "swrc", packing.centres);
    } else {
        say(r, "stage 2/3, the SWRC: kept");
    }
    throw_if_stopped(r.command);
    const int points = static_cast<int>(s.params.integer("study.sensitivity_points"));
    if (points > 0 && !std::filesystem::exists(f.dir / "sensitivity/curves.csv", ec)) {
        say(r, "stage 2/3, the capillary-stress estimate of the coupling's choices");
        use_threads(std::max(s.threads * s.jobs, 1));
        write_sensitivity(f.dir, run_sensitivity(check_specimen(f.specimen),
                                                 coupling::coupling_options(s.triaxial), s.suctions,
                                                 points));
    }
}

struct Test {
    double suction = 0.0;
    std::string model; ///< coupling.model of a compared test ("": the case's)
    std::string name;
    std::filesystem::path dir;
    bool done = false;
    pid_t pid = -1;
    int rc = 0;
    double started = -1.0, duration = 0.0; ///< in this session [s]
    bool resumed = false; ///< started in this session from its checkpoint (a part of a test)
};

/// The executable that runs the tests: dempnm itself, or the stand-in of DEMPNM_STUDY_TRIAXIAL
/// (tests of the study's plumbing).
std::string stand_in() {
    const char* exe = std::getenv("DEMPNM_STUDY_TRIAXIAL");
    return exe && *exe ? exe : "";
}

/// The commands of the tests, and of the collection of a planned study.
struct Commands {
    const StudySetup& setup;
    Folders f;
    std::string exe;
    std::filesystem::path case_file;

    /// The tests share their dry consolidation (the membrane's seating and the unloading to
    /// sigma_3, before the water attaches): the first to run writes it here, the others read it.
    std::filesystem::path shared_consolidation() const { return f.dir / "consolidation"; }
    bool shared_consolidation_written() const {
        std::error_code ec;
        return std::filesystem::exists(shared_consolidation() / "dry_consolidation.checkpoint", ec);
    }

    std::vector<std::string> test(const Test& t) const {
        std::vector<std::string> argv{exe, "triaxial", case_file.string()};
        for (const std::string& a :
             {std::string("--specimen"), f.specimen.string(), std::string("--suction"),
              number_arg(t.suction), std::string("--out"), t.dir.string(), std::string("--threads"),
              std::to_string(setup.threads), std::string("--shared-consolidation"),
              shared_consolidation().string(), std::string("--quiet")})
            argv.push_back(a);
        if (!t.model.empty()) {
            argv.push_back("--set");
            argv.push_back("coupling.model=" + t.model);
        }
        return argv;
    }

    /// The same command, case, overrides and folders as this one, with --collect (absolute
    /// paths: a scheduler's job may start elsewhere).
    std::vector<std::string> collect(const std::filesystem::path& folder) const {
        const StudyRequest& o = setup.request;
        std::vector<std::string> argv{executable_path().string(), o.command};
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
        for (const std::string& a : {std::string("--out"), folder.string(),
                                     std::string("--collect"), std::string("--quiet")})
            argv.push_back(a);
        return argv;
    }
};

void write_plan(const std::vector<Test>& tests, const Commands& cmd) {
    ClusterPlan plan;
    plan.folder = std::filesystem::absolute(cmd.f.dir);
    plan.threads_per_test = cmd.setup.threads;
    for (const auto& t : tests)
        plan.tests.push_back(cmd.test(t));
    plan.collect = cmd.collect(plan.folder);
    write_cluster_plan(plan);
    std::printf("study: %zu test command(s) in %s (one per line; run them anywhere that sees "
                "this folder, then 'dempnm study ... --out %s --collect'); on a Slurm "
                "cluster: bash %s (a job array, then the collection)\n",
                tests.size(), (cmd.f.dir / "plan.txt").c_str(), cmd.f.dir.c_str(),
                (plan.folder / "slurm_submit.sh").c_str());
}

/// How far the tests to run have come, 0 to 1: each counts by the strain it has written
/// (triaxial.csv) or, once a test has finished in this session, by its running time against the
/// mean duration of the finished ones (the consolidation before the shear writes no strain, so
/// until then the estimate is low). A test resumed from its checkpoint ran only a part of a test:
/// its duration is no test's, and its own running time says nothing of its progress.
double tests_progress(const std::vector<Test>& tests, std::size_t todo, double strain_target,
                      double now) {
    double work = 0.0, mean = 0.0;
    std::size_t timed = 0;
    for (const auto& t : tests)
        if (t.done && t.started >= 0.0 && !t.resumed) {
            mean += t.duration;
            ++timed;
        }
    if (timed > 0)
        mean /= static_cast<double>(timed);
    for (const auto& t : tests) {
        if (t.pid >= 0) {
            double f = std::min(1.0, test_axial_strain(t.dir) / strain_target);
            if (mean > 0.0 && !t.resumed)
                f = std::max(f, std::min(0.95, (now - t.started) / mean));
            work += f;
        } else if (t.started >= 0.0) {
            work += 1.0; // finished or failed in this session
        }
    }
    return todo > 0 ? work / static_cast<double>(todo) : 1.0;
}

/// Wait for the running tests that have ended; returns how many did. A failed test is added to
/// `failed`; on a requested stop the tests are asked to stop too.
std::size_t reap_tests(std::vector<Test>& tests, double now, std::vector<std::string>& failed) {
    std::size_t ended = 0;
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
        t.duration = now - t.started;
        ++ended;
        t.done = rc == 0 && test_complete(t.dir);
        if (!t.done && stop_requested() == 0)
            failed.push_back(t.name + " (exit " + std::to_string(rc) + ", see " +
                             (t.dir / "log.txt").string() + ")");
    }
    return ended;
}

/// Stage 3: the tests not yet finished, `jobs` at a time. Returns the failed ones.
std::vector<std::string> run_tests(std::vector<Test>& tests, const Commands& cmd) {
    const StudySetup& s = cmd.setup;
    const double strain_target = s.triaxial.number("triaxial.axial_strain_target");
    std::size_t todo = 0;
    for (const auto& t : tests)
        todo += !t.done;
    if (!s.request.quiet)
        std::fprintf(stderr,
                     "study: stage 3/3, %zu triaxial test(s) to run (%zu kept), %d at "
                     "a time, %d thread(s) each\n",
                     todo, tests.size() - todo, s.jobs, s.threads);
    Progress progress("tests", s.request.quiet, 10.0);
    std::vector<std::string> failed;
    std::size_t next = 0, running = 0, finished = 0;
    Timer stage;
    while (true) {
        // Until the first test has written the shared dry consolidation, it runs alone (so
        // that the others read it rather than each run it); a first test that fails before
        // writing it leaves the next one to run alone. A test resumed from its checkpoint is past
        // its consolidation and writes nothing: nothing waits for it.
        const auto writing = [&] {
            return !cmd.shared_consolidation_written() &&
                   std::any_of(tests.begin(), tests.end(),
                               [](const Test& t) { return t.pid >= 0 && !t.resumed; });
        };
        while (stop_requested() == 0 && running < static_cast<std::size_t>(s.jobs) &&
               next < tests.size() && !writing()) {
            Test& t = tests[next++];
            if (t.done)
                continue;
            io::ensure_directory(t.dir);
            t.resumed = std::filesystem::exists(t.dir / "triaxial.checkpoint");
            t.pid = spawn_process(cmd.test(t), t.dir / "log.txt");
            t.started = stage.seconds();
            ++running;
        }
        if (running == 0)
            break;
        const std::size_t ended = reap_tests(tests, stage.seconds(), failed);
        running -= ended;
        finished += ended;
        if (stop_requested() != 0)
            continue;
        const auto k = static_cast<std::size_t>(
            std::count_if(tests.begin(), tests.end(), [](const Test& t) { return t.done; }));
        char fig[160];
        std::snprintf(fig, sizeof fig, "test %zu of %zu running, %zu finished",
                      std::min(next, tests.size()), tests.size(), k);
        progress.update(tests_progress(tests, todo, strain_target, stage.seconds()), fig);
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    throw_if_stopped(s.request.command); // "study: stopped by signal N; rerun to resume"
    progress.finish(std::to_string(finished) + " test(s) run");
    return failed;
}

std::string failures(const std::string& who, const std::vector<std::string>& failed) {
    std::string list;
    for (const auto& f : failed)
        list += "\n  " + f;
    return who + ": " + std::to_string(failed.size()) + " test(s) failed" + list;
}

/// Stage 4: the analysis of the finished tests, the outputs, the figures.
void collect_outputs(const StudySetup& s, const Folders& f, const std::vector<Test>& tests,
                     const std::vector<std::string>& failed, const Timer& wall) {
    const StudyRequest& r = s.request;
    std::vector<StudyTest> results, compared;
    StudyContext ctx;
    for (const auto& t : tests) {
        if (!test_complete(t.dir))
            ctx.missing_suctions.push_back(t.suction);
        else if (t.model.empty())
            results.push_back(read_test(t.dir, t.suction, "tests/" + t.name));
        else
            compared.push_back(read_test(t.dir, t.suction, "tests/" + t.name));
    }
    if (results.empty() && !failed.empty())
        throw NumericalError(failures(r.command, failed));
    if (results.empty())
        throw InputError(r.command + ": no finished test in " + (f.dir / "tests").string() + ": " +
                         std::to_string(tests.size()) + " test(s) not finished" +
                         (r.collect ? " (run the commands of plan.txt first)" : ""));
    const io::JsonValue swrc = io::read_json_file(f.dir / "swrc" / "summary.json");
    ctx.air_entry_suction = swrc.number_at("drying.air_entry_suction_Pa");
    ctx.residual_suction = swrc.number_at("drying.residual_suction_Pa");
    ctx.case_toml = read_text(f.dir / "run.toml");
    ctx.stand_in = stand_in();
    ctx.specimen_dir = f.specimen.string();
    ctx.specimen_summary = read_text(f.specimen / "summary.json");
    ctx.fit_min = s.params.number("study.fit_min_suction");
    ctx.fit_max = s.params.number("study.fit_max_suction");
    ctx.sensitivity = read_sensitivity(f.dir);
    const auto analyse = [&](const std::vector<StudyTest>& tests) {
        std::vector<StudyTestFigures> figs;
        for (const auto& t : tests)
            figs.push_back(t.figures);
        return analyse_study(figs, results.front().confining_stress, ctx.air_entry_suction,
                             ctx.fit_min, ctx.fit_max);
    };
    const StudyAnalysis a = analyse(results);
    if (s.params.flag("study.compare_models")) {
        ModelResults other{other_model(s), {}, {}};
        for (const auto& t : results)
            if (t.suction == 0.0)
                other.tests.push_back(t); // the dry test is both models'
        other.tests.insert(other.tests.end(), compared.begin(), compared.end());
        other.analysis = analyse(other.tests);
        const std::vector<ModelResults> models{{s.triaxial.text("coupling.model"), results, a},
                                               std::move(other)};
        io::ensure_directory(f.dir / "tables");
        io::write_text_file(f.dir / "tables" / "model_comparison.csv",
                            model_comparison_csv(models));
        ctx.model_comparison_html = model_comparison_html(models);
    }
    write_study_outputs(f.dir, results, a, ctx);
    if (s.params.flag("study.plots")) {
        io::ensure_directory(f.dir / "plots");
        run_plot(r.command, "plot_study.py", {f.dir.string()}, r.quiet);
        std::error_code ec;
        if (std::filesystem::exists(f.specimen / "curves/preparation.csv", ec))
            run_plot(r.command, "plot_preparation.py",
                     {(f.specimen / "curves/preparation.csv").string(),
                      (f.dir / "plots/preparation.png").string()},
                     r.quiet);
    }
    if (!r.quiet)
        std::fprintf(stderr,
                     "study: s_e = %.3g kPa; largest peak strength %.3g kPa at s = %.3g kPa; "
                     "Ω = %.3g (R² %.3g, %zu tests); report %s (%s)\n",
                     a.air_entry_suction / 1e3, a.max_peak_strength / 1e3,
                     a.suction_of_max_peak_strength / 1e3, a.fit.omega, a.fit.r2, a.fit.used.size(),
                     (f.dir / "report.html").c_str(),
                     Progress::format_duration(wall.seconds()).c_str());
    if (!failed.empty())
        throw NumericalError(failures(r.command, failed) + "\n(the outputs hold the others)");
    if (r.collect && !ctx.missing_suctions.empty())
        throw InputError("study --collect: " + std::to_string(ctx.missing_suctions.size()) +
                         " planned test(s) not finished; the outputs hold the others");
}

} // namespace

StudySetup check_study(const ParamSet& params, const StudyRequest& request) {
    StudySetup s{request,
                 params,
                 ParamSet(prepare_schema()),
                 ParamSet(swrc_schema()),
                 ParamSet(triaxial_case_schema()),
                 {},
                 1,
                 1};
    if (!request.case_path.empty())
        check_sections(request);
    s.suctions = study_suctions(params);
    copy_matching(params, "", s.prepare);
    copy_matching(params, "swrc.", s.swrc);
    copy_matching(params, "", s.triaxial);
    (void)swrc_settings(s.swrc); // validated before any work
    if (!request.specimen.empty()) {
        (void)check_specimen(request.specimen);
        TriaxialRun probe; // the strain target against the specimen, its checkpoint
        probe.specimen_dir = request.specimen;
        check_triaxial(triaxial_params(s.triaxial), probe);
    } else {
        check_prepare_case(s.prepare);
        (void)triaxial_params(s.triaxial);
    }
    s.jobs = request.jobs > 0 ? request.jobs : static_cast<int>(params.integer("study.jobs"));
    s.threads = request.threads > 0 ? request.threads
                                    : static_cast<int>(params.integer("study.threads_per_test"));
    return s;
}

void run_study(const StudySetup& s) {
    const StudyRequest& r = s.request;
    const Folders f = folders(r);
    const std::string tri_case = s.triaxial.to_toml();
    const std::filesystem::path case_file = f.dir / "tests" / "triaxial.toml";
    { // A folder that holds the tests of another case is not resumed.
        std::error_code ec;
        if (std::filesystem::exists(case_file, ec) && read_text(case_file) != tri_case)
            throw InputError(f.dir.string() + ": holds triaxial tests of another case (" +
                             case_file.string() + " differs); give a new --out");
    }
    Timer wall;
    if (!r.collect) {
        start_run_folder(f.dir, s.params, r.command, s.threads);
        run_stages(s, f);
    }
    throw_if_stopped(r.command);
    io::ensure_directory(f.dir / "tests");
    if (!r.collect)
        io::write_text_file(case_file, tri_case);
    const std::string exe = stand_in().empty() ? executable_path().string() : stand_in();
    const Commands cmd{s, f, exe, case_file};
    std::vector<Test> tests;
    const auto add_test = [&](double suction, const std::string& model) {
        Test t;
        t.suction = suction;
        t.model = model;
        t.name = model.empty() ? test_folder_name(suction) : compared_test_folder(model, suction);
        t.dir = f.dir / "tests" / t.name;
        t.done = test_complete(t.dir);
        tests.push_back(t);
    };
    for (double suction : s.suctions)
        add_test(suction, "");
    if (s.params.flag("study.compare_models"))
        for (double suction : s.suctions)
            if (suction > 0.0) // the dry test has no water model
                add_test(suction, other_model(s));
    if (r.plan) {
        write_plan(tests, cmd);
        return;
    }
    const std::vector<std::string> failed =
        r.collect ? std::vector<std::string>{} : run_tests(tests, cmd);
    collect_outputs(s, f, tests, failed, wall);
}

} // namespace dempnm::lab
