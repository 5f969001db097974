// packwave._core: the Python binding of the C++ library (pybind11). A thin
// layer: each function adapts a use case of src/session/, the one the CLI's
// commands adapt too (apps/packwave/commands/*.cpp), so every number and every
// document is the CLI's; the Python package (python/packwave/) adds the
// argument types, the dict configuration and the progress bar.
//
// Long calls release the GIL; the progress callback takes it back, and a
// Python exception raised there (KeyboardInterrupt from Ctrl-C included, read
// with PyErr_CheckSignals) stops the run at the end of its current chunk, the
// state whole, and is raised again once the C++ call has returned.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <memory>
#include <optional>

#include "config/config.hpp"
#include "contact/liquid_bridge.hpp"
#include "core/errors.hpp"
#include "dynamics/contact_view.hpp"
#include "io/packing_file.hpp"
#include "io/path_table.hpp"
#include "io/state_file.hpp"
#include "report/reports.hpp"
#include "session/compress.hpp"
#include "session/laboratory.hpp"
#include "session/moduli.hpp"
#include "session/prepare.hpp"
#include "session/pulse.hpp"
#include "session/run.hpp"
#include "session/setup.hpp"

namespace py = pybind11;
using namespace packwave;

namespace {

/// A packing held by Python: the simulation, and where it came from.
struct State {
  std::shared_ptr<Simulation> sim;
  std::string file;  ///< empty when made in memory
  std::string format;
  /// Threads "auto" not yet measured: the first run or path of this state times
  /// one thread against auto_threads() on copies and keeps the faster, as the
  /// CLI does (dynamics/simulation.hpp, measured_auto_threads).
  bool threads_unmeasured = false;
  /// The last run or path renumbered the grains along a Morton curve
  /// (dynamics/grain_order.hpp): arrays taken before it are in the old order.
  bool renumbered = false;
};

/// The Python exception of a callback, kept until the GIL-free call returns.
struct PendingError {
  std::optional<py::error_already_set> error;
  /// Call `cb(info)` with the GIL; false (stop) when it raised or Ctrl-C came.
  bool call(const py::object& cb, const std::function<py::dict()>& info) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      error.emplace();
      return false;
    }
    if (cb.is_none()) return true;
    try {
      const py::object r = cb(info());
      return r.is_none() || r.cast<bool>();
    } catch (py::error_already_set& e) {
      error.emplace(std::move(e));
      return false;
    }
  }
  void rethrow() {
    if (error) {
      py::error_already_set e = std::move(*error);
      error.reset();
      throw e;
    }
  }
};

py::object json_object(const Json& j) { return py::module_::import("json").attr("loads")(json_text(j)); }

py::array_t<double> vec3_array(const std::vector<Vec3>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) m(static_cast<py::ssize_t>(i), k) = v[i][k];
  return a;
}

template <class T>
py::array_t<T> vector_array(const std::vector<T>& v) {
  return py::array_t<T>(static_cast<py::ssize_t>(v.size()), v.data());
}

py::dict contacts_of(const Simulation& sim) {
  const std::vector<ContactView> c = touching_contacts(sim);
  const auto n = static_cast<py::ssize_t>(c.size());
  py::array_t<std::int64_t> i(n), j(n);
  py::array_t<double> branch({n, py::ssize_t{3}}), normal({n, py::ssize_t{3}}), ft({n, py::ssize_t{3}});
  py::array_t<double> fn(n), fne(n), h(n), kn(n), kt(n);
  py::array_t<bool> sliding(n);
  auto I = i.mutable_unchecked<1>(), J = j.mutable_unchecked<1>();
  auto B = branch.mutable_unchecked<2>(), N = normal.mutable_unchecked<2>(), FT = ft.mutable_unchecked<2>();
  auto FN = fn.mutable_unchecked<1>(), FNE = fne.mutable_unchecked<1>(), H = h.mutable_unchecked<1>();
  auto KN = kn.mutable_unchecked<1>(), KT = kt.mutable_unchecked<1>();
  auto S = sliding.mutable_unchecked<1>();
  for (py::ssize_t k = 0; k < n; ++k) {
    const ContactView& v = c[static_cast<size_t>(k)];
    I(k) = v.i, J(k) = v.j;
    for (int d = 0; d < 3; ++d)
      B(k, d) = v.branch[d], N(k, d) = v.normal[d], FT(k, d) = v.tangential_force[d];
    FN(k) = v.normal_force, FNE(k) = v.normal_elastic, H(k) = v.overlap;
    KN(k) = v.normal_stiffness, KT(k) = v.tangential_stiffness;
    S(k) = v.sliding;
  }
  py::dict d;
  d["i"] = i, d["j"] = j, d["branch"] = branch, d["normal"] = normal, d["normal_force"] = fn;
  d["elastic_normal_force"] = fne, d["tangential_force"] = ft, d["overlap"] = h;
  d["normal_stiffness"] = kn, d["tangential_stiffness"] = kt, d["sliding"] = sliding;
  return d;
}

State load(const std::string& path, const Config& cfg, int threads) {
  PackingFormat format;
  Simulation sim = read_packing(path, cfg, threads, &format);
  return {std::make_shared<Simulation>(std::move(sim)), path, to_string(format), threads < 1};
}

/// The configuration of a use case on `st`: once its threads are measured (or
/// were given), the count it has, so that the use case keeps it.
Config for_state(const State& st, Config cfg) {
  if (!st.threads_unmeasured) cfg.run.threads = st.sim->threads();
  return cfg;
}

py::tuple prepare(const std::string& protocol, const Config& cfg, const py::object& progress,
                  const std::string& output, bool resume, const std::string& from) {
  const session::PrepareRequest request{to_enum<Protocol>(protocol), from, output, resume};
  PendingError pending;
  session::PrepareObserver observer;
  observer.progress = [&](const session::PrepareProgress& p) {
    return pending.call(progress, [&] {
      py::dict d;
      d["stage"] = to_string(p.stage);
      d["step"] = p.step;
      d["force_evaluations"] = p.evaluations;
      d["pressure"] = p.pressure;
      d["phi"] = p.phi;
      d["worst_residual"] = p.worst_residual;
      return d;
    });
  };
  session::PrepareResult r;
  {
    py::gil_scoped_release release;
    r = session::prepare(cfg, request, observer);
  }
  pending.rethrow();
  if (r.already_complete) {
    const std::filesystem::path dir(output);
    State st = load((dir / (std::string("state") + kStateExtension)).string(), cfg,
                    static_cast<int>(cfg.run.threads));
    return py::make_tuple(st, json_object(read_json(dir / "summary.json")));
  }
  // As the CLI's exit 1: the state left the model's domain, nothing written.
  if (!r.left_domain.empty() && PyErr_WarnEx(PyExc_RuntimeWarning, r.left_domain.c_str(), 1) != 0)
    throw py::error_already_set();
  auto sim = std::make_shared<Simulation>(std::move(*r.sim));
  return py::make_tuple(
      State{sim, r.state_path.string(), r.state_path.empty() ? "" : to_string(PackingFormat::State)},
      json_object(r.summary));
}

/// `packwave laboratory`: the summary (summary.json); a stopped run raises
/// what stopped it (Ctrl-C, the callback's exception) or returns its status.
py::object laboratory(const Config& cfg, const py::object& progress, const std::string& output, bool resume,
                      bool deposit_only) {
  PendingError pending;
  session::LaboratoryResult r;
  {
    py::gil_scoped_release release;
    r = session::laboratory(cfg, {output, resume, deposit_only}, [&](const session::LaboratoryEvent& e) {
      return pending.call(progress, [&] {
        py::dict d;
        d["stage"] = e.stage;
        d["step"] = e.step;
        d["grains"] = e.grains;
        d["time"] = e.time;
        d["expected_steps"] = e.expected_steps;
        return d;
      });
    });
  }
  pending.rethrow();
  if (r.json.is_null()) {
    py::dict d;
    d["status"] = r.stopped ? "stopped" : "numerical_trouble";
    d["message"] = r.message;
    return d;
  }
  return json_object(r.json);
}

py::object moduli(const State& st, const Config& cfg, const std::vector<Vec3>& directions, bool probe) {
  session::ModuliResult r;
  {
    py::gil_scoped_release release;
    r = session::moduli(*st.sim, cfg, {directions, probe, st.file});
  }
  if (!st.file.empty()) r.json["file"] = st.file;
  return json_object(r.json);
}

py::array_t<double> traces_array(const Traces& tr) {
  const py::ssize_t nr = static_cast<py::ssize_t>(tr.value.size());
  const py::ssize_t ns = nr ? static_cast<py::ssize_t>(tr.value[0].size()) : 0;
  py::array_t<double> a({nr, ns});
  auto v = a.mutable_unchecked<2>();
  for (py::ssize_t k = 0; k < nr; ++k)
    for (py::ssize_t i = 0; i < ns; ++i) v(k, i) = tr.value[k][i];
  return a;
}

/// A pulse (session/pulse.hpp): pulse.json as a dict, with `time` [s],
/// `signals` [m/s] and `stresses` [Pa] (receivers x samples) as arrays.
py::object pulse(const State& st, const PulseParams& given, bool allow_unrelaxed, const Config& cfg,
                 const py::object& progress, const std::string& output) {
  session::PulseRequest request;
  request.params = given;
  request.params.threads = static_cast<int>(cfg.run.threads);
  request.allow_unrelaxed = allow_unrelaxed;
  request.output = output;
  request.state = st.file;
  PendingError pending;
  session::PulseResult r;
  {
    py::gil_scoped_release release;
    r = session::pulse(*st.sim, cfg, request, [&](double fraction) {
      return pending.call(progress, [&] {
        py::dict d;
        d["fraction"] = fraction;
        return d;
      });
    });
  }
  pending.rethrow();
  py::dict out = json_object(r.json);
  const Traces& t = r.piston ? r.piston->traces : r.record.traces;
  py::array_t<double> time(static_cast<py::ssize_t>(t.value.empty() ? 0 : t.value[0].size()));
  auto tm = time.mutable_unchecked<1>();
  for (py::ssize_t k = 0; k < tm.shape(0); ++k) tm(k) = t.start + double(k) * t.interval;
  out["time"] = time;
  out["signals"] = traces_array(t);
  if (r.piston)
    out["pistons"] = traces_array(r.piston->ends);
  else
    out["stresses"] = traces_array(r.record.stress);
  return out;
}

py::object run(State& st, long steps, const std::optional<double>& pressure,
               const std::optional<double>& strain_rate, const std::optional<double>& friction,
               const Config& cfg, const py::object& progress, const std::string& output) {
  session::RunRequest request;
  request.steps = steps;
  request.output = output;
  request.friction = friction;
  if (pressure) request.drive = CellDrive::isotropic_pressure(*pressure);
  if (strain_rate) request.drive = CellDrive::isotropic_strain_rate(*strain_rate);
  const Config local = for_state(st, cfg);
  PendingError pending;
  session::RunResult r;
  {
    py::gil_scoped_release release;
    r = session::run(
        *st.sim, local, request,
        [&](const session::RunProgress& p) {
          return pending.call(progress, [&] {
            py::dict d;
            d["step"] = p.done;
            d["steps"] = p.steps;
            d["pressure"] = p.pressure;
            d["phi"] = p.phi;
            return d;
          });
        },
        session::ArgumentStyle::Python);
  }
  st.threads_unmeasured = false;
  st.renumbered = r.json.value("renumbered", false);
  pending.rethrow();
  // As the CLI's exit 1: the run stopped where it left the model's domain, nothing written.
  if (!r.left_domain.empty() && PyErr_WarnEx(PyExc_RuntimeWarning, r.left_domain.c_str(), 1) != 0)
    throw py::error_already_set();
  return json_object(r.json);
}

/// A loading path (session/compress.hpp), the state advanced in place; the
/// path table's text (io/path_table.hpp).
std::string compress(State& st, const std::string& path, std::optional<int> axis,
                     const std::vector<double>& pressures, bool cycle, std::optional<double> axial_strain,
                     std::optional<int> strain_steps, bool with_moduli, const Config& cfg,
                     const py::object& progress, const std::string& output, bool resume) {
  const std::optional<Loading> loading = parse_enum<Loading>(path);
  if (!loading) throw InputError("path: expects " + expected_names<Loading>() + ", got '" + path + "'");
  session::CompressRequest request{*loading,     axis,        pressures, cycle,  axial_strain,
                                   strain_steps, with_moduli, output,    resume, st.file};
  session::check_compress_request(request, session::ArgumentStyle::Python);
  const Config local = for_state(st, cfg);
  PendingError pending;
  session::CompressObserver observer;
  observer.step = [&](const session::CompressStep& s) {
    return pending.call(progress, [&] {
      py::dict d;
      d["index"] = s.result.point.index;
      d["points"] = s.points;
      d["pressure"] = s.result.stats.pressure;
      d["equilibrium"] = s.result.outcome.equilibrium;
      return d;
    });
  };
  observer.checked = [&](const Simulation&, const EquilibriumResiduals&) {
    return pending.call(py::none(), {});
  };
  session::CompressResult r;
  {
    py::gil_scoped_release release;
    r = session::compress(*st.sim, local, request, observer, session::ArgumentStyle::Python);
  }
  st.threads_unmeasured = false;
  st.renumbered = r.renumbered;
  pending.rethrow();
  // The table so far, and why it ends early (session/compress.hpp).
  if (!r.left_domain.empty() && PyErr_WarnEx(PyExc_RuntimeWarning, r.left_domain.c_str(), 1) != 0)
    throw py::error_already_set();
  return format_path_table(r.rows);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "packwave's C++ library (see the package packwave for the documented API)";
  m.attr("__version__") = PACKWAVE_VERSION;
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);

  py::class_<Config>(m, "Config")
      .def(py::init<>())
      .def("to_toml", [](const Config& c) { return config_toml(c); })
      .def_property_readonly("threads", [](const Config& c) { return c.run.threads; });
  m.def(
      "parse_config",
      [](const std::string& text, const std::string& source, const std::optional<Config>& base) {
        return parse_config(text, source, base ? *base : Config{});
      },
      py::arg("text"), py::arg("source"), py::arg("base") = py::none());
  m.def(
      "load_config", [](const std::string& p) { return load_config(p); }, py::arg("path"));
  m.def("default_config_toml", &default_config_toml);
  m.def("declared_value_error", &declared_value_error, py::arg("key"), py::arg("text"));
  // The names of the enums the package's arguments take, from their tables
  // (core/names.hpp), by the tables' own `what`.
  m.def(
      "enum_names",
      [](const std::string& what) {
        const auto of = [&]<class E>(E) { return what == EnumNames<E>::what; };
        if (of(Protocol{})) return enum_names<Protocol>();
        if (of(Loading{})) return enum_names<Loading>();
        if (of(WaveType{})) return enum_names<WaveType>();
        if (of(SourceSignal{})) return enum_names<SourceSignal>();
        if (of(PulseSample{})) return enum_names<PulseSample>();
        throw InputError("enum_names: no table named '" + what + "'");
      },
      py::arg("what"));

  py::class_<State>(m, "State")
      .def_property_readonly("grains", [](const State& s) { return s.sim->grains().size(); })
      .def_property_readonly("positions",
                             [](const State& s) {
                               const Simulation& sim = *s.sim;
                               std::vector<Vec3> r;
                               r.reserve(sim.grains().size());
                               for (const Vec3& red : sim.grains().reduced)
                                 r.push_back(sim.cell().matrix() * red);
                               return vec3_array(r);
                             })
      .def_property_readonly("reduced_positions",
                             [](const State& s) { return vec3_array(s.sim->grains().reduced); })
      .def_property_readonly("radii", [](const State& s) { return vector_array(s.sim->grains().radius); })
      .def_property_readonly("masses", [](const State& s) { return vector_array(s.sim->grains().mass); })
      .def_property_readonly("velocities",
                             [](const State& s) { return vec3_array(s.sim->grains().velocity); })
      .def_property_readonly("angular_velocities",
                             [](const State& s) { return vec3_array(s.sim->grains().omega); })
      .def_property_readonly("forces", [](const State& s) { return vec3_array(s.sim->grains().force); })
      .def_property_readonly("torques", [](const State& s) { return vec3_array(s.sim->grains().torque); })
      .def_property_readonly("cell", [](const State& s) { return Eigen::Matrix3d(s.sim->cell().matrix()); })
      .def_property_readonly("stress", [](const State& s) { return Eigen::Matrix3d(s.sim->stress()); })
      .def_property_readonly("velocity_gradient",
                             [](const State& s) { return Eigen::Matrix3d(s.sim->velocity_gradient()); })
      .def_property_readonly("pressure", [](const State& s) { return s.sim->pressure(); })
      .def_property_readonly("phi", [](const State& s) { return s.sim->solid_fraction(); })
      .def_property_readonly("step", [](const State& s) { return s.sim->step(); })
      .def_property_readonly("time", [](const State& s) { return s.sim->time(); })
      .def_property_readonly("friction", [](const State& s) { return s.sim->law().friction; })
      .def_property_readonly("time_step", [](const State& s) { return s.sim->integration().time_step; })
      .def_property_readonly("threads", [](const State& s) { return s.sim->threads(); })
      .def_readonly("file", &State::file)
      .def_readonly("renumbered", &State::renumbered)
      .def("set_threads",
           [](State& s, int t) {
             s.sim->set_threads(t);
             s.threads_unmeasured = false;
           })
      .def("contacts", [](const State& s) { return contacts_of(*s.sim); })
      .def("info",
           [](const State& s) {
             Json o = packing_info_json(*s.sim, packing_stats(*s.sim));
             if (!s.file.empty()) o["file"] = s.file, o["format"] = s.format;
             return json_object(o);
           })
      .def("save",
           [](const State& s, const std::string& path) {
             check_output_path(path);
             (void)output_format(path);
             write_packing(path, *s.sim);
           })
      .def("copy", [](const State& s) {
        return State{std::make_shared<Simulation>(*s.sim), s.file, s.format, s.threads_unmeasured};
      });

  // The liquid bridge's law for plots and checks (contact/liquid_bridge.hpp):
  // flat arrays in, the forces out; the Python package broadcasts.
  using Flat = py::array_t<double, py::array::c_style | py::array::forcecast>;
  m.def(
      "bridge_force",
      [](const Flat& gap, const Flat& radius1, const Flat& radius2, const Flat& volume,
         double surface_tension, double contact_angle, const std::string& law) {
        const LiquidBridgeParams p = liquid_bridge_params(surface_tension, contact_angle, law);
        auto vec = [](const Flat& a) { return std::vector<double>(a.data(), a.data() + a.size()); };
        return vector_array(bridge_forces(p, vec(gap), vec(radius1), vec(radius2), vec(volume)));
      },
      py::arg("gap"), py::arg("radius1"), py::arg("radius2"), py::arg("volume"), py::arg("surface_tension"),
      py::arg("contact_angle"), py::arg("law"));
  m.def("load", &load, py::arg("path"), py::arg("config"), py::arg("threads"));
  m.def("prepare", &prepare, py::arg("protocol"), py::arg("config"), py::arg("progress"),
        py::arg("output") = "", py::arg("resume") = false, py::arg("from_state") = "");
  py::class_<PulseParams>(m, "PulseParams")
      .def(py::init([](const Config& cfg) { return cfg.pulse; }))
      .def_readwrite("axis", &PulseParams::axis)
      .def_property(
          "wave", [](const PulseParams& p) { return std::string(to_string(p.wave)); },
          [](PulseParams& p, const std::string& w) { p.wave = to_enum<WaveType>(w); })
      .def_property(
          "signal", [](const PulseParams& p) { return std::string(to_string(p.signal)); },
          [](PulseParams& p, const std::string& s) { p.signal = to_enum<SourceSignal>(s); })
      .def_readwrite("copies", &PulseParams::copies)
      .def_readwrite("damping_ratio", &PulseParams::damping_ratio)
      .def_readwrite("duration", &PulseParams::duration)
      .def_readwrite("inverted_pair", &PulseParams::inverted_pair)
      .def("set_scale", &session::set_pulse_scale, py::arg("wavelength"), py::arg("frequency"));
  m.def("pulse", &pulse, py::arg("state"), py::arg("params"), py::arg("allow_unrelaxed"), py::arg("config"),
        py::arg("progress"), py::arg("output") = "");
  m.def("moduli", &moduli, py::arg("state"), py::arg("config"), py::arg("directions"), py::arg("probe"));
  m.def("laboratory", &laboratory, py::arg("config"), py::arg("progress"), py::arg("output"),
        py::arg("resume") = false, py::arg("deposit_only") = false);
  m.def("run", &run, py::arg("state"), py::arg("steps"), py::arg("pressure"), py::arg("strain_rate"),
        py::arg("friction"), py::arg("config"), py::arg("progress"), py::arg("output") = "");
  m.def("compress", &compress, py::arg("state"), py::arg("path"), py::arg("axis"), py::arg("pressures"),
        py::arg("cycle"), py::arg("axial_strain"), py::arg("strain_steps"), py::arg("moduli"),
        py::arg("config"), py::arg("progress"), py::arg("output") = "", py::arg("resume") = false);
}
