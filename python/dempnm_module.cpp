// dempnm._dempnm: the Python module's native part. It runs the CLI's own commands (apps/dempnm,
// cli.hpp) from an argument vector with the GIL released, turns their errors into Python
// exceptions with the same messages, reports progress to a Python callable and stops a run cleanly
// on Ctrl-C. The Python API (run, defaults, load) is python/dempnm/__init__.py.
#include "case_util.hpp"
#include "cli.hpp"
#include "commands.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/core/interrupt.hpp"
#include "dempnm/core/parameters.hpp"
#include "dempnm/core/progress.hpp"
#include "dempnm/lab/process.hpp"

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <csignal>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <omp.h>
#include <optional>

namespace py = pybind11;

namespace {

/// The thread count of a run that names none: the one this process started with (OMP_NUM_THREADS
/// or every core), as a fresh `dempnm` process would use, whatever an earlier run set.
int g_default_threads = 1;

extern "C" void on_sigint(int sig) {
    dempnm::request_stop(sig);
}

/// SIGINT asks the run for a clean stop while it holds this (only on Python's main thread, where
/// Python itself handles signals, and unless SIGINT is ignored); the interpreter's handler is back
/// afterwards.
class SigintDuringRun {
  public:
    explicit SigintDuringRun(bool install) : installed_(install) {
        if (!installed_)
            return;
        sigaction(SIGINT, nullptr, &previous_);
        if (previous_.sa_handler == SIG_IGN) { // Ctrl-C is ignored in this process: it stays so
            installed_ = false;
            return;
        }
        struct sigaction sa = {};
        sa.sa_handler = on_sigint;
        sigemptyset(&sa.sa_mask);
        sigaction(SIGINT, &sa, nullptr);
    }
    ~SigintDuringRun() {
        if (installed_)
            sigaction(SIGINT, &previous_, nullptr);
    }
    SigintDuringRun(const SigintDuringRun&) = delete;
    SigintDuringRun& operator=(const SigintDuringRun&) = delete;

  private:
    bool installed_;
    struct sigaction previous_ = {};
};

/// Installs the progress callable as the progress sink for the duration of a run. The callable
/// runs with the GIL; an exception it raises stops the run and is raised by run().
class ProgressToPython {
  public:
    explicit ProgressToPython(py::object callback) : callback_(std::move(callback)) {
        if (callback_.is_none())
            return;
        previous_ = dempnm::set_progress_sink([this](const std::string& stage, double fraction,
                                                     const std::string& figures, bool done) {
            py::gil_scoped_acquire gil;
            if (error_)
                return;
            try {
                callback_(stage, fraction, figures, done);
            } catch (py::error_already_set& e) {
                error_.emplace(std::move(e));
                dempnm::request_stop(-1);
            }
        });
        active_ = true;
    }
    ~ProgressToPython() {
        if (active_)
            dempnm::set_progress_sink(std::move(previous_));
    }
    ProgressToPython(const ProgressToPython&) = delete;
    ProgressToPython& operator=(const ProgressToPython&) = delete;

    /// Raise what the callable raised, if anything (with the GIL).
    void rethrow() {
        if (error_) {
            py::error_already_set e = std::move(*error_);
            error_.reset();
            throw e;
        }
    }

  private:
    py::object callback_;
    dempnm::ProgressSink previous_;
    std::optional<py::error_already_set> error_;
    bool active_ = false;
};

bool on_main_thread() {
    const py::module_ threading = py::module_::import("threading");
    return threading.attr("current_thread")().is(threading.attr("main_thread")());
}

/// Run one command (the CLI's arguments without the program name).
void run(const std::vector<std::string>& args, py::object progress) {
    dempnm::clear_stop();
    omp_set_num_threads(g_default_threads);
    ProgressToPython sink(std::move(progress));
    std::optional<dempnm::Interrupted> stopped;
    std::exception_ptr failed;
    {
        SigintDuringRun sigint(on_main_thread());
        py::gil_scoped_release release;
        try {
            dempnm::app::run_command(args);
        } catch (const dempnm::Interrupted& e) {
            stopped.emplace(e);
        } catch (...) {
            failed = std::current_exception();
        }
        std::fflush(stdout); // the commands print with C stdio, Python has its own buffers
        std::fflush(stderr);
    }
    sink.rethrow();
    if (failed) {
        dempnm::clear_stop();
        std::rethrow_exception(failed);
    }
    const int sig = dempnm::stop_requested();
    dempnm::clear_stop();
    if (stopped) {
        if (stopped->signal() == SIGINT) {
            PyErr_SetString(PyExc_KeyboardInterrupt, stopped->what());
            throw py::error_already_set();
        }
        throw dempnm::NumericalError(stopped->what());
    }
    if (sig == SIGINT) // after the last check: the run is complete, Python handles the Ctrl-C
        PyErr_SetInterrupt();
}

/// A command's case-file schema, as one dict per key.
py::list schema(const std::string& command) {
    const dempnm::ParamSet p(dempnm::app::case_schema(command));
    py::list out;
    for (const dempnm::ParamSpec& s : p.schema()) {
        py::dict d;
        d["key"] = s.key;
        d["unit"] = s.unit;
        d["doc"] = s.doc;
        using dempnm::ParamKind;
        const auto typed = [&d](const char* type, const py::object& value) {
            d["type"] = type;
            d["default"] = value;
        };
        switch (s.kind) {
        case ParamKind::number:
            typed("number", py::float_(p.number(s.key)));
            break;
        case ParamKind::integer:
            typed("integer", py::int_(p.integer(s.key)));
            break;
        case ParamKind::boolean:
            typed("boolean", py::bool_(p.flag(s.key)));
            break;
        case ParamKind::text:
            typed("text", py::str(p.text(s.key)));
            d["choices"] = s.choices;
            break;
        case ParamKind::number_list:
            typed("number_list", py::cast(p.numbers(s.key)));
            d["min_count"] = s.min_count;
            d["max_count"] = s.max_count; // 0: any number
            break;
        }
        if (s.kind == ParamKind::integer) { // the allowed range, inclusive
            d["min"] = static_cast<std::int64_t>(s.min);
            d["max"] = static_cast<std::int64_t>(s.max);
        } else if (s.kind == ParamKind::number || s.kind == ParamKind::number_list) {
            d["min"] = s.min;
            d["max"] = s.max;
        }
        out.append(d);
    }
    return out;
}

} // namespace

PYBIND11_MODULE(_dempnm, m) {
    m.doc() = "dempnm's native part: the CLI's commands, run in this process";
    g_default_threads = omp_get_max_threads();
    const py::object runtime_error = py::reinterpret_borrow<py::object>(PyExc_RuntimeError);
    static py::exception<dempnm::InputError> error(m, "Error", runtime_error);
    static py::exception<dempnm::InputError> input_error(m, "InputError", error);
    static py::exception<dempnm::NumericalError> numerical_error(m, "NumericalError", error);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p)
                std::rethrow_exception(p);
        } catch (const dempnm::InputError& e) {
            PyErr_SetString(input_error.ptr(), e.what());
        } catch (const dempnm::NumericalError& e) {
            PyErr_SetString(numerical_error.ptr(), e.what());
        } catch (const py::error_already_set&) {
            throw;
        } catch (const py::builtin_exception&) {
            throw;
        } catch (const std::exception& e) {
            PyErr_SetString(error.ptr(), e.what());
        }
    });
    m.def("run", &run, py::arg("args"), py::arg("progress") = py::none(),
          "Run one dempnm command from its command-line arguments (without 'dempnm').");
    m.def("schema", &schema, py::arg("command"),
          "The case-file schema of a command: one dict per key (key, type, default, unit, ...).");
    m.def("case_commands", &dempnm::app::case_commands, "The commands that read a case file.");
    m.def(
        "set_executable", [](const std::string& exe) { dempnm::lab::set_executable_path(exe); },
        py::arg("path"), "The dempnm executable that a study starts for its triaxial tests.");
    m.attr("executable") = DEMPNM_EXECUTABLE;
}
