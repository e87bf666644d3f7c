// SPDX-License-Identifier: BSD-3-Clause
// phdlab._core: the C++ side of the Python module (python/phdlab/ wraps it). Experiments run, sessions
// step and laws evaluate here with the GIL released; Python sees InputError / SimulationError with the
// command line's one-line messages, and Ctrl-C (KeyboardInterrupt) stops a run through phd::Interrupted.
//
// Arrays handed to Python own the C++ vector they view (a capsule frees it): no copy per sample.
#include <pybind11/complex.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <csignal>
#include <cstdint>
#include <exception>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "controllers/impedance.h"
#include "controllers/joint_impedance.h"
#include "experiments/analysis.h"
#include "experiments/experiment.h"
#include "experiments/key_table.h"
#include "experiments/output.h"
#include "experiments/rod_session.h"
#include "experiments/session.h"
#include "experiments/sweep_collect.h"
#include "experiments/sweep_run.h"
#include "experiments/sweep_spec.h"
#include "physics/errors.h"
#include "render/gl_context.h"
#include "render/image.h"
#include "render/scene_renderer.h"

namespace py = pybind11;
using namespace phd;

namespace {

// ---- Arrays without copies ----

// A numpy array that owns `v` (moved into a capsule).
py::array_t<double> own_array(std::vector<double>&& v) {
  auto* heap = new std::vector<double>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  return py::array_t<double>(static_cast<py::ssize_t>(heap->size()), heap->data(), owner);
}

py::array_t<std::complex<double>> own_array(std::vector<std::complex<double>>&& v) {
  auto* heap = new std::vector<std::complex<double>>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<std::complex<double>>*>(p); });
  return py::array_t<std::complex<double>>(static_cast<py::ssize_t>(heap->size()), heap->data(), owner);
}

// A 1-D float64 array as a vector (one memcpy; numpy converts other dtypes and strides first).
std::vector<double> to_vector(const py::array_t<double, py::array::c_style | py::array::forcecast>& a, const char* what) {
  if (a.ndim() != 1) throw std::invalid_argument(std::string(what) + ": expected a 1-D array");
  return std::vector<double>(a.data(), a.data() + a.size());
}

// ---- Running C++ while Python can still say stop ----

// Runs `work` on a worker thread with the GIL released; every 20 ms the calling thread takes the GIL
// back and lets Python handle its signals. A KeyboardInterrupt (Ctrl-C, _thread.interrupt_main) asks
// the work to stop through phd's interrupt_signal() (it throws phd::Interrupted at its next poll, and
// its output folder is removed), then propagates once the worker has finished.
template <class F>
auto run_interruptible(F work) -> decltype(work()) {
  using R = decltype(work());
  std::packaged_task<R()> task(std::move(work));
  std::future<R> result = task.get_future();
  std::thread worker(std::move(task));
  bool interrupted = false;
  while (true) {
    bool ready;
    {
      py::gil_scoped_release release;
      ready = result.wait_for(std::chrono::milliseconds(20)) == std::future_status::ready;
    }
    if (ready) break;
    if (PyErr_CheckSignals() != 0) {
      interrupted = true;
      exp::interrupt_signal().store(SIGINT);
      py::gil_scoped_release release;
      result.wait();
      break;
    }
  }
  worker.join();
  if (interrupted) {
    exp::interrupt_signal().store(0);
    try {
      result.get();  // the work's own outcome is dropped: the user asked to stop
    } catch (...) {
    }
    throw py::error_already_set();  // the KeyboardInterrupt PyErr_CheckSignals raised
  }
  return result.get();
}

// The Python error a phd::Interrupted that escaped (a signal delivered outside Python's handler) becomes.
void translate_interrupted(const Interrupted& e) {
  exp::interrupt_signal().store(0);
  PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
}

// ---- Experiments ----

py::list list_experiments() {
  py::list out;
  for (const exp::ExperimentInfo& e : exp::list_experiments()) {
    py::dict d;
    d["name"] = e.name;
    d["description"] = e.description;
    d["path"] = e.path;
    out.append(d);
  }
  return out;
}

py::object key_default(const exp::KeySpec& k) {
  return std::visit(
      [](const auto& v) -> py::object {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::monostate>) {
          return py::none();
        } else {
          return py::cast(v);
        }
      },
      k.def);
}

// The key table of an experiment's kind (as `phdlab keys EXPERIMENT`), one dict per key.
py::list keys(const std::string& name_or_path) {
  const std::string path = exp::resolve_experiment(name_or_path);
  const exp::KeyTable& table = exp::key_table(exp::experiment_kind(path));
  py::list out;
  for (const exp::KeySpec& k : table.keys()) {
    py::dict d;
    d["key"] = k.key;
    d["type"] = k.type_text();
    d["default"] = key_default(k);
    d["default_text"] = k.default_text();
    d["range"] = k.range_text();
    d["min"] = k.min;
    d["max"] = k.max;
    d["choices"] = k.choices;
    d["unit"] = k.unit;
    d["description"] = k.description;
    d["kind"] = table.kind();
    out.append(d);
  }
  return out;
}

// A run's tables as {case: {table: {column: array}}} in case order (a list of (name, tables) pairs).
py::list records_to_python(exp::RunRecords&& records) {
  py::list cases;
  for (exp::CaseRecords& c : records.cases) {
    py::dict tables;
    for (auto& [table_name, table] : c.tables) {
      py::dict columns;
      for (std::size_t i = 0; i < table.names.size(); ++i) columns[py::str(table.names[i])] = own_array(std::move(table.columns[i]));
      tables[py::str(table_name)] = columns;
    }
    cases.append(py::make_tuple(c.name, tables));
  }
  return cases;
}

// run_experiment with the outputs written only when out is given; returns (summary.json text, out
// folder or None, case tables).
py::tuple run(const std::string& name_or_path, const std::vector<std::string>& overrides, std::optional<std::uint64_t> seed,
              int jobs, std::optional<std::string> out, bool figures, bool progress) {
  exp::RunOptions options;
  options.overrides = overrides;
  options.seed = seed;
  options.jobs = jobs;
  options.progress = progress;
  options.figures = figures;
  options.write_outputs = out.has_value();
  if (out) {
    if (out->empty()) throw InputError("out: expected a folder path, got an empty string");
    options.out_dir = *out;
  }
  auto records = std::make_shared<exp::RunRecords>();
  options.records = records.get();
  exp::RunOutcome outcome = run_interruptible([&] { return exp::run_experiment(name_or_path, options); });
  py::object out_dir = outcome.out_dir.empty() ? py::object(py::none()) : py::object(py::str(outcome.out_dir));
  return py::make_tuple(outcome.summary.dump(2) + "\n", out_dir, records_to_python(std::move(*records)));
}

// ---- Sweeps ----

// A sweep's results table as {column: list} (numbers, strings, bools; None where a cell is empty).
py::dict table_to_python(const exp::SweepTable& table) {
  py::dict columns;
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    py::list values;
    for (const auto& row : table.rows) {
      const nlohmann::json& v = row[c];
      if (v.is_null()) values.append(py::none());
      else if (v.is_boolean()) values.append(py::bool_(v.get<bool>()));
      else if (v.is_number()) values.append(py::float_(v.get<double>()));
      else values.append(py::str(v.get<std::string>()));
    }
    columns[py::str(table.columns[c])] = values;
  }
  return columns;
}

// As `phdlab sweep run FILE [--out DIR] [--jobs N] [--rerun-failed] [--force] --quiet`: plans and checks
// every point, runs those not complete, writes results and figures; returns (out_dir, selected, ran,
// skipped, failed, table).
py::tuple sweep(const std::string& name_or_path, std::optional<std::string> out, std::optional<int> jobs,
                bool rerun_failed, bool force) {
  exp::SweepOptions options;
  if (out) {
    if (out->empty()) throw InputError("out: expected a folder path, got an empty string");
    options.out_dir = *out;
  }
  if (jobs) {
    if (*jobs < 1) throw InputError("jobs: expected a number of threads >= 1, got " + std::to_string(*jobs));
    options.jobs = *jobs;
  }
  options.progress = false;
  options.rerun_failed = rerun_failed;
  options.force = force;
  options.figures = true;  // results.csv and the figures, as `phdlab sweep run` writes them
  auto [r, table] = run_interruptible([&] {
    const exp::SweepSpec spec = exp::load_sweep(name_or_path, options.jobs);
    exp::SweepRunResult result = exp::run_sweep(spec, options);
    exp::SweepTable results = exp::collect_sweep(result.out_dir);  // the table returned to Python
    return std::make_pair(std::move(result), std::move(results));
  });
  return py::make_tuple(r.out_dir, r.selected, r.ran, r.skipped, r.failed, table_to_python(table));
}

// As `phdlab sweep collect DIR`: the results table of a (possibly partial) sweep folder, also written
// to DIR/results.csv and results.json.
py::dict collect(const std::string& dir) {
  const exp::SweepTable table = run_interruptible([&] {
    exp::SweepTable t = exp::collect_sweep(dir);
    exp::write_sweep_results(dir, t);
    return t;
  });
  return table_to_python(table);
}

// ---- Sessions ----

// A Python callable as a rod law: called with the GIL (taken back while the session steps without it).
// The reference lives in a shared_ptr whose last owner drops it under the GIL, so copies of the law made
// without the GIL (while a session rebuilds its cases) are safe.
struct PythonLaw {
  std::shared_ptr<py::object> fn;
  double operator()(double dq_rad, double dqd_rad_s, double t_s) const {
    py::gil_scoped_acquire gil;
    return (*fn)(dq_rad, dqd_rad_s, t_s).cast<double>();
  }
};

std::shared_ptr<py::object> hold(py::object fn) {
  return std::shared_ptr<py::object>(new py::object(std::move(fn)), [](py::object* p) {
    py::gil_scoped_acquire gil;
    delete p;
  });
}

class PySession {
 public:
  PySession(const std::string& name_or_path, const std::vector<std::string>& overrides, std::optional<std::uint64_t> seed) {
    exp::RunOptions options;
    options.overrides = overrides;
    options.seed = seed;
    py::gil_scoped_release release;  // PD "match" cases simulate their target while the session opens
    s_ = exp::open_session(name_or_path, options);
  }

  // n ticks of every case, in chunks between which Python handles its signals (Ctrl-C stops between two
  // ticks; the session stays usable at the tick reached).
  void step(std::int64_t n) {
    if (n < 0) throw InputError("step: expected a number of ticks >= 0, got " + std::to_string(n));
    constexpr std::int64_t kChunk = 64;
    while (n > 0) {
      const std::int64_t k = std::min(n, kChunk);
      {
        py::gil_scoped_release release;
        s_->step(k);
      }
      n -= k;
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (s_->done()) break;
    }
  }

  void set(const std::string& key, const std::string& toml_value) {
    py::gil_scoped_release release;  // at t = 0 the cases are rebuilt (and PD "match" identified)
    s_->set(key, toml_value);
  }

  void reset() {
    py::gil_scoped_release release;
    s_->reset();
  }

  // The latest tick of every case: [cases, channels] (a copy: the session overwrites its own each tick).
  py::array_t<double> samples() const {
    const std::size_t nc = static_cast<std::size_t>(s_->num_cases()), nch = s_->channels().size();
    py::array_t<double> out(std::vector<py::ssize_t>{static_cast<py::ssize_t>(nc), static_cast<py::ssize_t>(nch)});
    auto w = out.mutable_unchecked<2>();
    for (std::size_t c = 0; c < nc; ++c) {
      const std::span<const double> v = s_->sample(static_cast<int>(c));
      for (std::size_t j = 0; j < nch; ++j) w(c, j) = v[j];
    }
    return out;
  }

  py::array_t<double> sample(int c) const {
    check_case(c);
    const std::span<const double> v = s_->sample(c);
    return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());  // copied
  }

  double value(int c, const std::string& channel) const {
    check_case(c);
    try {
      return s_->value(c, channel);
    } catch (const std::out_of_range&) {
      throw InputError("no channel '" + channel + "' (channels: " + join(s_->channels()) + ")");
    }
  }

  std::vector<std::string> case_names() const {
    std::vector<std::string> out;
    for (int c = 0; c < s_->num_cases(); ++c) out.push_back(s_->case_name(c));
    return out;
  }

  void set_law(int c, py::object fn) {
    check_case(c);
    if (fn.is_none()) {
      exp::set_rod_custom_law(*s_, c, {});
      return;
    }
    if (!PyCallable_Check(fn.ptr())) throw InputError("set_law: expected a function fn(dq_rad, dqd_rad_s, t_s) -> torque_Nm");
    exp::set_rod_custom_law(*s_, c, PythonLaw{hold(std::move(fn))});
  }

  // The scene as it stands, drawn offscreen (OSMesa) at width x height px into a PNG.
  void snapshot(const std::string& path, int width, int height) {
    if (width <= 0 || height <= 0 || width > 8192 || height > 8192) {
      throw InputError("snapshot: expected a size in (0, 8192] px, got " + std::to_string(width) + " x " + std::to_string(height));
    }
    render::Scene scene = s_->scene();
    py::gil_scoped_release release;
    if (!gl_) gl_ = render::create_osmesa_context();
    gl_->make_current();
    if (!renderer_) renderer_ = std::make_unique<render::SceneRenderer>(*gl_);
    render::write_png(path, renderer_->render(scene, width, height));
  }

  exp::Session& session() { return *s_; }

 private:
  void check_case(int c) const {
    if (c < 0 || c >= s_->num_cases()) {
      throw InputError("case " + std::to_string(c) + ": no such case (the session has " + std::to_string(s_->num_cases()) +
                       ": " + join(case_names()) + ")");
    }
  }
  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  }

  std::unique_ptr<exp::Session> s_;
  std::unique_ptr<render::GlContext> gl_;
  std::unique_ptr<render::SceneRenderer> renderer_;
};

// ---- Laws ----

// One law's parameters from a dict, validated as the experiment reader validates them.
ctrl::JointImpedance law_from(const std::string& type, const py::dict& p) {
  ctrl::JointImpedance law;
  auto get = [&](const char* name, double fallback) { return p.contains(name) ? p[name].cast<double>() : fallback; };
  if (type == "pd") {
    law.type = ctrl::ImpedanceType::Pd;
    law.pd = {get("k", law.pd.k_Nm_per_rad), get("b", law.pd.b_Nms_per_rad)};
  } else if (type == "phd") {
    law.type = ctrl::ImpedanceType::Phd;
    law.phd = {get("k", law.phd.k_Nm_per_rad), get("beta", law.phd.beta), get("n", law.phd.n_Nm), get("d", law.phd.d_rad_s)};
  } else if (type == "hyperbola") {
    law.type = ctrl::ImpedanceType::Hyperbola;
    law.hyperbola = {get("k", law.hyperbola.k_Nm_per_rad), get("beta", law.hyperbola.beta),
                     get("lambda_", law.hyperbola.lambda_Nm2)};
  } else if (type == "reid") {
    law.type = ctrl::ImpedanceType::Reid;
    law.reid = {get("k", law.reid.k_Nm_per_rad), get("eta", law.reid.eta)};
  } else {
    throw InputError("law '" + type + "': expected one of pd, phd, hyperbola, reid");
  }
  try {
    law.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(type + ": " + e.what());
  }
  return law;
}

// The law over broadcast arrays dq, dqd: (spring, damping) [N m], each element by the C++ law itself.
py::tuple law_torque(const std::string& type, const py::dict& params, py::array_t<double> dq, py::array_t<double> dqd) {
  const ctrl::JointImpedance law = law_from(type, params);
  auto spring = py::vectorize([law](double q, double qd) { return law.torque(q, qd).spring_Nm; });
  auto damping = py::vectorize([law](double q, double qd) { return law.torque(q, qd).damping_Nm; });
  return py::make_tuple(spring(dq, dqd), damping(dq, dqd));
}

double nominal_zeta(const std::string& type, const py::dict& params, double inertia_kgm2) {
  return law_from(type, params).nominal_zeta(inertia_kgm2);
}

// ---- Analysis ----

py::dict frf_dict(exp::Frf&& f) {
  py::dict d;
  d["f_hz"] = own_array(std::move(f.f_hz));
  d["h"] = own_array(std::move(f.h));
  d["resolution_hz"] = f.resolution_hz;
  d["f_lo_hz"] = f.f_lo_hz;
  d["f_hi_hz"] = f.f_hi_hz;
  return d;
}

exp::Frf frf_from(py::array_t<double> f_hz, py::array_t<std::complex<double>, py::array::c_style | py::array::forcecast> h) {
  exp::Frf f;
  f.f_hz = to_vector(f_hz, "f_hz");
  if (h.ndim() != 1 || static_cast<std::size_t>(h.size()) != f.f_hz.size()) {
    throw std::invalid_argument("h: expected a 1-D array as long as f_hz");
  }
  f.h.assign(h.data(), h.data() + h.size());
  return f;
}

py::dict fit_dict(const exp::ComplexStiffnessFit& fit) {
  py::dict d;
  d["k"] = fit.k;
  d["J"] = fit.J;
  d["b"] = fit.b;
  d["h"] = fit.h;
  d["zeta"] = fit.zeta();
  d["zeta_msd"] = fit.zeta_msd();
  d["zeta_hysteretic"] = fit.zeta_hysteretic();
  d["natural_frequency_hz"] = fit.natural_frequency_hz();
  d["rms_log_error"] = fit.rms_log_error;
  d["bins"] = fit.bins;
  return d;
}

py::dict cycles_dict(const std::vector<exp::LoopCycle>& cycles) {
  std::vector<double> begin, end, f, e, a, z;
  for (const exp::LoopCycle& c : cycles) {
    begin.push_back(static_cast<double>(c.begin));
    end.push_back(static_cast<double>(c.end));
    f.push_back(c.f_hz);
    e.push_back(c.energy_J);
    a.push_back(c.amplitude_rad);
    z.push_back(c.zeta);
  }
  py::dict d;
  d["begin"] = own_array(std::move(begin));
  d["end"] = own_array(std::move(end));
  d["f_hz"] = own_array(std::move(f));
  d["energy_J"] = own_array(std::move(e));
  d["amplitude_rad"] = own_array(std::move(a));
  d["zeta"] = own_array(std::move(z));
  return d;
}

std::vector<exp::LoopCycle> cycles_from(const py::dict& d) {
  const std::vector<double> f = to_vector(d["f_hz"].cast<py::array_t<double>>(), "cycles['f_hz']");
  const std::vector<double> a = to_vector(d["amplitude_rad"].cast<py::array_t<double>>(), "cycles['amplitude_rad']");
  const std::vector<double> z = to_vector(d["zeta"].cast<py::array_t<double>>(), "cycles['zeta']");
  if (a.size() != f.size() || z.size() != f.size()) throw std::invalid_argument("cycles: columns of different lengths");
  std::vector<exp::LoopCycle> out(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    out[i].f_hz = f[i];
    out[i].amplitude_rad = a[i];
    out[i].zeta = z[i];
  }
  return out;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "PHD Lab's C++ core (use the phdlab package)";

  // Errors: the command line's kinds and one-line messages.
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<SimulationError> simulation_error(m, "SimulationError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Interrupted& e) {
      translate_interrupted(e);
    } catch (const InputError& e) {
      input_error(e.what());
    } catch (const SimulationError& e) {
      simulation_error(e.what());
    }
  });

  m.def("data_dir", &exp::data_dir);
  m.def("list_experiments", &list_experiments);
  m.def("keys", &keys, py::arg("name_or_path"));
  m.def("run", &run, py::arg("name_or_path"), py::arg("overrides"), py::arg("seed"), py::arg("jobs"), py::arg("out"),
        py::arg("figures"), py::arg("progress"));
  m.def("sweep", &sweep, py::arg("name_or_path"), py::arg("out"), py::arg("jobs"), py::arg("rerun_failed"),
        py::arg("force"));
  m.def("collect", &collect, py::arg("dir"));

  py::class_<PySession>(m, "Session")
      .def(py::init<const std::string&, const std::vector<std::string>&, std::optional<std::uint64_t>>(),
           py::arg("name_or_path"), py::arg("overrides"), py::arg("seed"))
      .def("step", &PySession::step, py::arg("n") = 1)
      .def("set", &PySession::set, py::arg("key"), py::arg("toml_value"))
      .def("reset", &PySession::reset)
      .def("samples", &PySession::samples)
      .def("sample", &PySession::sample, py::arg("case"))
      .def("value", &PySession::value, py::arg("case"), py::arg("channel"))
      .def("set_law", &PySession::set_law, py::arg("case"), py::arg("fn"))
      .def("snapshot", &PySession::snapshot, py::arg("path"), py::arg("width"), py::arg("height"))
      .def_property_readonly("case_names", &PySession::case_names)
      .def_property_readonly("kind", [](PySession& s) { return s.session().kind(); })
      .def_property_readonly("channels", [](PySession& s) { return s.session().channels(); })
      .def_property_readonly("dt_s", [](PySession& s) { return s.session().dt_s(); })
      .def_property_readonly("total_ticks", [](PySession& s) { return s.session().total_ticks(); })
      .def_property_readonly("tick", [](PySession& s) { return s.session().tick(); })
      .def_property_readonly("time_s", [](PySession& s) { return s.session().time_s(); })
      .def_property_readonly("done", [](PySession& s) { return s.session().done(); })
      .def_property_readonly("resolved_toml", [](PySession& s) { return s.session().resolved_toml(); });

  m.def("law_torque", &law_torque, py::arg("type"), py::arg("params"), py::arg("dq_rad"), py::arg("dqd_rad_s"));
  m.def("nominal_zeta", &nominal_zeta, py::arg("type"), py::arg("params"), py::arg("inertia_kgm2"));

  m.def(
      "compute_frf",
      [](py::array_t<double> u, py::array_t<double> y, double dt_s, double f_lo_hz, double f_hi_hz) {
        std::vector<double> uv = to_vector(u, "input"), yv = to_vector(y, "output");
        exp::Frf f;
        {
          py::gil_scoped_release release;
          f = exp::compute_frf(uv, yv, dt_s, f_lo_hz, f_hi_hz);
        }
        return frf_dict(std::move(f));
      },
      py::arg("input"), py::arg("output"), py::arg("dt_s"), py::arg("f_lo_hz"), py::arg("f_hi_hz"));
  m.def(
      "fit_complex_stiffness",
      [](py::array_t<double> f_hz, py::array_t<std::complex<double>, py::array::c_style | py::array::forcecast> h,
         double f_lo_hz, double f_hi_hz) {
        const exp::Frf frf = frf_from(f_hz, h);
        exp::ComplexStiffnessFit fit;
        {
          py::gil_scoped_release release;
          fit = exp::fit_complex_stiffness(frf, f_lo_hz, f_hi_hz);
        }
        return fit_dict(fit);
      },
      py::arg("f_hz"), py::arg("h"), py::arg("f_lo_hz"), py::arg("f_hi_hz"));
  m.def(
      "complex_stiffness_model",
      [](double k, double J, double b, double h, py::array_t<double> f_hz) {
        exp::ComplexStiffnessFit fit;
        fit.k = k;
        fit.J = J;
        fit.b = b;
        fit.h = h;
        return py::vectorize([fit](double f) { return fit.model(f); })(f_hz);
      },
      py::arg("k"), py::arg("J"), py::arg("b"), py::arg("h"), py::arg("f_hz"));
  m.def(
      "match_pd_damping",
      [](py::array_t<double> f_hz, py::array_t<std::complex<double>, py::array::c_style | py::array::forcecast> h, double k,
         double J, double f_lo_hz, double f_hi_hz) { return exp::match_pd_damping(frf_from(f_hz, h), k, J, f_lo_hz, f_hi_hz); },
      py::arg("f_hz"), py::arg("h"), py::arg("k"), py::arg("J"), py::arg("f_lo_hz"), py::arg("f_hi_hz"));
  m.def(
      "response_cycles",
      [](double dt_s, py::array_t<double> disp, py::array_t<double> tau, double k, double min_swing_rad) {
        const std::vector<double> d = to_vector(disp, "disp_rad"), t = to_vector(tau, "tau_Nm");
        if (d.size() != t.size()) throw std::invalid_argument("disp_rad and tau_Nm: expected arrays of the same length");
        return cycles_dict(exp::response_cycles(dt_s, d, t, k, min_swing_rad));
      },
      py::arg("dt_s"), py::arg("disp_rad"), py::arg("tau_Nm"), py::arg("k"), py::arg("min_swing_rad"));
  m.def(
      "chirp_cycles",
      [](double f0_hz, double f1_hz, double duration_s, double start_s, double dt_s, py::array_t<double> disp,
         py::array_t<double> tau, double k) {
        const std::vector<double> d = to_vector(disp, "disp_rad"), t = to_vector(tau, "tau_Nm");
        if (d.size() != t.size()) throw std::invalid_argument("disp_rad and tau_Nm: expected arrays of the same length");
        exp::Chirp chirp;
        chirp.f0_hz = f0_hz;
        chirp.f1_hz = f1_hz;
        chirp.duration_s = duration_s;
        chirp.start_s = start_s;
        return cycles_dict(exp::chirp_cycles(chirp, dt_s, d, t, k));
      },
      py::arg("f0_hz"), py::arg("f1_hz"), py::arg("duration_s"), py::arg("start_s"), py::arg("dt_s"), py::arg("disp_rad"),
      py::arg("tau_Nm"), py::arg("k"));
  m.def(
      "loop_zeta",
      [](const py::dict& cycles, double f_res_hz, double rel_band, double min_relative_amplitude) {
        int used = 0;
        const double z = exp::loop_zeta(cycles_from(cycles), f_res_hz, rel_band, min_relative_amplitude, &used);
        return py::make_tuple(z, used);
      },
      py::arg("cycles"), py::arg("f_res_hz"), py::arg("rel_band"), py::arg("min_relative_amplitude"));
}
