// dempnm: the command-line front end. Only what belongs to the process lives here (the OpenMP wait
// policy, chosen before libgomp starts, and the signal handlers); the commands are the dempnm_cli
// library (cli.hpp, one cmd_<name>.cpp file per subcommand), which the Python module links too.
#include "case_util.hpp"
#include "cli.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

namespace {

/// How many cores other programs keep busy now: the busy share of all CPUs' time in /proc/stat
/// over 100 ms while this process sleeps, after 50 ms (a program started beside this one, as the
/// reader of its output in a pipeline, is busy for its first few tens of ms), times the CPU
/// count; −1 where it cannot be read. (The load average would count this program's own previous
/// runs for a minute.)
double cores_busy_now() {
    const auto sample = [](double& busy, double& total) {
        FILE* f = std::fopen("/proc/stat", "r");
        if (f == nullptr)
            return false;
        double v[8] = {};
        const int n = std::fscanf(f, "cpu %lf %lf %lf %lf %lf %lf %lf %lf", &v[0], &v[1], &v[2],
                                  &v[3], &v[4], &v[5], &v[6], &v[7]);
        std::fclose(f);
        if (n < 5)
            return false;
        total = 0.0;
        for (double x : v)
            total += x;
        busy = total - v[3] - v[4]; // all but idle and iowait
        return true;
    };
    double b0 = 0, t0 = 0, b1 = 0, t1 = 0;
    usleep(50000);
    if (!sample(b0, t0))
        return -1.0;
    usleep(100000);
    if (!sample(b1, t1) || !(t1 > t0))
        return -1.0;
    return (b1 - b0) / (t1 - t0) * static_cast<double>(sysconf(_SC_NPROCESSORS_ONLN));
}

/// How waiting OpenMP threads wait, chosen from the machine's load (issues 8 and 18). dempnm
/// meets a barrier every timestep. By default libgomp spins ~300,000 times before it sleeps: on
/// a machine where another program runs, a spinning thread takes the core from the thread it
/// waits for, and `--threads` = cores ran at half speed; there a passive wait (sleep at once) is
/// right. On an idle machine the passive wait's wake-ups cost about as much as the second thread
/// gains (5,000 spheres, 2 threads: 1.0–1.1× of 1 thread passive, 1.6–1.9× with the default
/// spin; docs/architecture.md). So: libgomp's default when other programs keep less than half a
/// core busy at the start, passive otherwise. libgomp reads its environment when it is loaded,
/// before main, so the choice is made by starting again with the variable set; a user's own
/// OMP_WAIT_POLICY or GOMP_SPINCOUNT is left alone. The results do not depend on it.
void choose_wait_policy(int argc, char** argv) {
    if (std::getenv("OMP_WAIT_POLICY") != nullptr || std::getenv("GOMP_SPINCOUNT") != nullptr)
        return;
    // Only where threads meet at barriers: not for one thread, help, --check or print-defaults
    // (the 150 ms of the measurement would be the whole cost of those).
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        if (a == "--check" || a == "--help" || a == "-h" || a == "--version" ||
            a == "print-defaults" || a == "--threads=1" ||
            (a == "--threads" && k + 1 < argc && std::string(argv[k + 1]) == "1"))
            return;
    }
    // A busy first window is measured again: a program that has just ended (the previous run of
    // a script, its MPI launcher) can fill one window; a steady load fills both. (Once in ten
    // two-thread repeats of bench/compare_lammps.sh a single window chose the passive wait on an
    // idle machine, and that run went at the one-thread speed.)
    double busy = cores_busy_now();
    if (busy >= 0.5)
        busy = std::min(busy, cores_busy_now());
    // Idle: spin-then-sleep with libgomp's documented default count, set explicitly: with neither
    // variable set, this libgomp (GCC 12) waited like a passive one (2 threads 12-13 M
    // particle-steps/s against 19-20 M with GOMP_SPINCOUNT=300000, 5,000 spheres).
    const bool idle = busy >= 0.0 && busy < 0.5;
    if (setenv(idle ? "GOMP_SPINCOUNT" : "OMP_WAIT_POLICY", idle ? "300000" : "passive", 1) != 0)
        return;
    execv("/proc/self/exe", argv);
    // Only on failure (no /proc): carry on with the default policy.
}

} // namespace

int main(int argc, char** argv) {
    choose_wait_policy(argc, argv);
    dempnm::app::allow_signal_handlers(); // Ctrl-C stops a run cleanly (core/interrupt.hpp)
    return dempnm::app::cli_main(argc, argv);
}
