// `packwave pulse STATE`: the laboratory's measurement in the dynamics, a pulse
// sent along one axis of the sample and recorded at receivers (wave/pulse.hpp,
// docs/physics.md section 11): DIR/signals.csv, DIR/pulse.json and the figures
// of the embedded scripts/pulse_figures.py.
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "config/setup.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_table.hpp"
#include "io/directory_lock.hpp"
#include "io/json.hpp"
#include "io/path_table.hpp"
#include "packwave/commands/commands.hpp"
#include "packwave/commands/study_scheduler.hpp"
#include "packwave/embedded.hpp"
#include "packwave/progress.hpp"

namespace packwave::cli {

namespace {

namespace fs = std::filesystem;

struct PulseCommand : Command {
  std::string file;
  std::string axis = "z";
  std::string wave = "P";
  std::string output;
  int copies = 0;
  double wavelength = 0.0;
  std::string signal;
  double amplitude = 0.0;
  double damping = -1.0;
  int receivers = 0;
  double duration = 0.0;
  bool allow_unrelaxed = false;
  bool single = false;
  bool no_figures = false;

  void add_to(CLI::App& app, Common& common) override {
    sub_ = app.add_subcommand(
        "pulse", "send a pulse through an equilibrium state and measure its time of flight and dispersion");
    sub_->add_option("STATE", file,
                     "packwave state (.pwstate) or LAMMPS data file of a packing in equilibrium")
        ->required()
        ->check(existing_file());
    sub_->add_option("--axis", axis, "propagation axis, x, y or z (default z, the oedometer's)")
        ->check(one_of({"x", "y", "z"}));
    sub_->add_option("--wave", wave, "P (polarised along the axis) or S (across it: x->y, y->z, z->x)")
        ->check(one_of(enum_names<WaveType>()));
    sub_->add_option("--output", output, "output directory (signals.csv, stresses.csv, pulse.json, figures/)")
        ->required();
    sub_->add_option("--copies", copies,
                     "the sample repeated K times along the axis (default: a path of at least pulse.min_path "
                     "diameters)")
        ->check(integer_in(1, 1000));
    sub_->add_option("--wavelength", wavelength,
                     "dominant wavelength in mean grain diameters (default pulse.wavelength, 20); the "
                     "frequency follows from the stiffness-matrix speed")
        ->check(number_in(2.0, 1e6, "diameters"));
    sub_->add_option("--signal", signal, "source wavelet, ricker or sine-burst (default pulse.signal)")
        ->check(one_of(enum_names<SourceSignal>()));
    sub_->add_option("--amplitude", amplitude,
                     "peak strain of the emitted wave, V0 / V (default pulse.amplitude, 1e-7)")
        ->check(number_in(1e-15, 1e-3, ""));
    sub_->add_option(
            "--damping", damping,
            "contact damping ratio zeta during the pulse (default: the state's contact.damping_ratio)")
        ->check(number_in(0.0, 10.0, ""));
    sub_->add_option("--receivers", receivers,
                     "receiver slabs at equal distances (default pulse.receivers, 16)")
        ->check(integer_in(2, 1000));
    sub_->add_option("--duration", duration,
                     "simulated time [s] (default: until the pulse has passed the last receiver)")
        ->check(positive_number("s"));
    sub_->add_flag("--allow-unrelaxed", allow_unrelaxed,
                   "send the pulse through a state that is not in equilibrium (its residual forces move it)");
    sub_->add_flag("--single", single,
                   "one run at +V0 (default: +V0 and -V0, keeping the half difference; pulse.inverted_pair)");
    sub_->add_flag("--no-figures", no_figures, "do not make the figures (no python3-matplotlib needed)");
    add_common(sub_, common);
  }

  int run(const Common& common) override {
    keep_freed_memory();  // a stiffness solve per point (command.hpp)
    const Config cfg = load_common(common);
    PulseParams p = cfg.pulse;
    p.axis = axis[0] - 'x';
    p.wave = to_enum<WaveType>(wave);
    p.copies = copies;
    if (sub_->count("--wavelength")) p.wavelength = wavelength;
    if (!signal.empty()) p.signal = to_enum<SourceSignal>(signal);
    if (sub_->count("--amplitude")) p.amplitude = amplitude;
    if (damping >= 0.0) p.damping_ratio = damping;
    if (receivers > 0) p.receivers = receivers;
    p.duration = duration;
    if (single) p.inverted_pair = false;
    p.threads = static_cast<int>(cfg.run.threads);
    check_output_path(output);
    if (fs::path(file).extension() == ".csv") return run_table(common, cfg, p);
    const Simulation sim = checked_state(file, cfg, p.threads);
    const fs::path dir(output);
    Progress progress(common.json);
    const Sent r = send(sim, p, dir, progress, !no_figures);
    r.json["state"] = file;
    write_file_atomically(dir / "pulse.json", r.json.dump(2) + "\n");
    if (common.json)
      print_json(r.json);
    else
      print_text(r.record, r.analysis, p, r.json["wall_seconds"].get<double>(),
                 r.json["particle_steps"].get<long>(), dir, r.plot_rc == 0 && !no_figures);
    if (r.record.status != PulseStatus::Ok) {
      std::fprintf(stderr, "packwave: the pulse did not complete (%s): %s\n", to_string(r.record.status),
                   r.record.message.c_str());
      return 1;
    }
    if (r.plot_rc != 0) {
      std::fprintf(stderr,
                   "packwave: the figures could not be made (%s; see %s): install python3-matplotlib "
                   "(scripts/bootstrap.sh does), or pass --no-figures\n",
                   r.plot_rc == 127 ? "no /usr/bin/python3" : "the figure script failed",
                   (dir / "figures.log").c_str());
      return 1;
    }
    return 0;
  }

  /// The state of `path`, refused (InputError) when it is not in equilibrium
  /// unless --allow-unrelaxed, with the friction of the loading paths
  /// (config/setup.hpp, prepare_pulse_state).
  [[nodiscard]] Simulation checked_state(const std::string& path, const Config& cfg, int threads) const {
    Simulation sim = read_packing(path, cfg, std::max(1, threads));
    prepare_pulse_state(sim, cfg, allow_unrelaxed, path,
                        "relax it (packwave compress) or pass --allow-unrelaxed");
    return sim;
  }

  struct Sent {
    PulseRecord record;
    PulseAnalysis analysis;
    mutable Json json;
    int plot_rc = 0;
  };

  /// One pulse into `dir`: signals.csv, the figures (when asked); pulse.json is the caller's.
  static Sent send(const Simulation& sim, const PulseParams& p, const fs::path& dir, Progress& progress,
                   bool figures) {
    Sent out;
    const auto start = std::chrono::steady_clock::now();
    out.record = run_pulse(sim, p, [&](double fraction) {
      progress.update(fmt::format("pulse {} {:.0f}%", to_string(p.wave), 100.0 * fraction));
      return true;
    });
    progress.finish();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.analysis = analyse_pulse(out.record, p);
    Json& j = out.json;
    j = pulse_json(out.record, out.analysis, p);
    j["wall_seconds"] = wall;
    const long particle_steps = out.record.grains * out.record.steps * (p.inverted_pair ? 2 : 1);
    j["particle_steps"] = particle_steps;
    j["particle_steps_per_second"] = wall > 0.0 ? double(particle_steps) / wall : 0.0;
    j["threads"] = sim.threads();
    fs::create_directories(dir);
    const DirectoryLock lock(dir);
    if (out.record.status == PulseStatus::Ok) {
      write_file_atomically(dir / "signals.csv", pulse_signals_csv(out.record.traces));
      write_file_atomically(dir / "stresses.csv", pulse_signals_csv(out.record.stress));
    }
    if (out.record.status == PulseStatus::Ok && figures) {
      write_file_atomically(dir / "pulse.json", j.dump(2) + "\n");  // the script reads it
      write_file_atomically(dir / "pulse_figures.py", embedded_pulse_script());
      const std::string python = "/usr/bin/python3";
      out.plot_rc = fs::exists(python)
                        ? *wait_child(spawn_child({python, (dir / "pulse_figures.py").string(), dir.string()},
                                                  (dir / "figures.log").string()),
                                      true)
                        : 127;
    }
    return out;
  }

  /// `packwave pulse DIR/path.csv`: P and S pulses through every state of a
  /// path table (the study's pulse stage, study.pulse), each into
  /// OUTPUT/<state>_<wave>/, and OUTPUT/pulses.csv, one row per row of the
  /// table (speeds empty where the step was not in equilibrium or the pulse
  /// failed). A pulse whose pulse.json is there and ok is read, not sent again.
  int run_table(const Common& common, const Config& cfg, PulseParams p) {
    if (sub_->count("--wave"))
      throw InputError(fmt::format("{}: --wave: a path table gets both P and S pulses", file));
    const std::vector<PathRow> rows = read_path_table(file);
    const fs::path dir(output), base = fs::path(file).parent_path();
    CsvTable out;
    out.header = {"state",      "target_pressure", "p",   "V_P_tof", "V_S_tof",
                  "V_P_matrix", "V_S_matrix",      "Q_P", "Q_S",     "warnings"};
    Progress progress(common.json);
    int failed = 0;
    for (const PathRow& row : rows) {
      std::vector<std::string> line{row.state, fmt::format("{:.9g}", row.target_pressure),
                                    fmt::format("{:.9g}", row.p)};
      std::string speeds[2], matrix[2], q[2];
      long warnings = 0;
      if (row.equilibrium) {
        std::optional<Simulation> sim;
        for (const WaveType w : {WaveType::P, WaveType::S}) {
          const int k = w == WaveType::P ? 0 : 1;
          const fs::path sub = dir / fmt::format("{}_{}", fs::path(row.state).stem().string(), to_string(w));
          Json j;
          if (fs::exists(sub / "pulse.json")) j = read_json(sub / "pulse.json");
          if (!j.is_object() || j.value("status", "") != "ok") {
            if (!sim) sim.emplace(checked_state((base / row.state).string(), cfg, p.threads));
            p.wave = w;
            const Sent r = send(*sim, p, sub, progress, !no_figures);
            r.json["state"] = (base / row.state).string();
            write_file_atomically(sub / "pulse.json", r.json.dump(2) + "\n");
            j = r.json;
            if (!common.json)
              fmt::print("{} {}: {} m/s by cross-correlation, {} from the stiffness matrix\n", row.state,
                         to_string(w), j["velocity_xcorr"].dump(), j["velocity_stiffness"].dump());
          }
          if (j.value("status", "") != "ok" || !j["velocity_xcorr"].is_number()) {
            ++failed;
            continue;
          }
          speeds[k] = fmt::format("{:.9g}", j["velocity_xcorr"].get<double>());
          matrix[k] = fmt::format("{:.9g}", j["velocity_stiffness"].get<double>());
          if (j["attenuation"]["quality_factor"].is_number())
            q[k] = fmt::format("{:.6g}", j["attenuation"]["quality_factor"].get<double>());
          warnings += static_cast<long>(j["warnings"].size());
        }
      }
      line.insert(line.end(),
                  {speeds[0], speeds[1], matrix[0], matrix[1], q[0], q[1], std::to_string(warnings)});
      out.rows.push_back(line);
    }
    fs::create_directories(dir);
    write_file_atomically(dir / "pulses.csv", out.str());
    if (common.json)
      print_json(Json{{"table", (dir / "pulses.csv").string()}, {"failed", failed}});
    else
      fmt::print("wrote {}\n", (dir / "pulses.csv").string());
    return failed > 0 ? 1 : 0;
  }

  static void print_text(const PulseRecord& r, const PulseAnalysis& a, const PulseParams& p, double wall,
                         long particle_steps, const fs::path& dir, bool figures) {
    const double d = r.diameter;
    fmt::print("pulse               {} along {}, {} grains ({} copies of {:.2f} d), receivers to {:.1f} d\n",
               to_string(p.wave), char('x' + p.axis), r.grains, r.copies, r.period_length / d,
               r.traces.distance.empty() ? 0.0 : r.traces.distance.back() / d);
    fmt::print("source              {}, f {:.4g} kHz, wavelength {:g} d, peak strain {:.3g}, zeta {:.3g}\n",
               to_string(r.wavelet.kind), r.wavelet.frequency / 1e3, p.wavelength, p.amplitude,
               r.damping_ratio);
    if (r.status != PulseStatus::Ok) {
      fmt::print("status              {}: {}\n", to_string(r.status), r.message);
      return;
    }
    auto v = [](double x) { return x > 0.0 ? fmt::format("{:.2f}", x) : std::string("none"); };
    fmt::print(
        "velocity (m/s)      first arrival {}  envelope peak {}  cross-correlation {}  stiffness matrix {}\n",
        v(a.first_arrival.velocity), v(a.envelope_peak.velocity), v(a.cross_correlation.velocity),
        v(r.velocity_stiffness));
    fmt::print("attenuation         alpha {:.4g} 1/m  Q {}\n", a.attenuation.alpha,
               a.attenuation.q ? fmt::format("{:.3g}", *a.attenuation.q) : std::string("none (no decay)"));
    if (!a.dispersion.empty())
      fmt::print("dispersion          phase velocity {:.2f} m/s at {:.4g} kHz .. {:.2f} m/s at {:.4g} kHz\n",
                 a.dispersion.front().phase_velocity, a.dispersion.front().frequency / 1e3,
                 a.dispersion.back().phase_velocity, a.dispersion.back().frequency / 1e3);
    fmt::print("steps               {} x {} in {:.1f} s ({:.3g} particle-steps/s)\n", p.inverted_pair ? 2 : 1,
               r.steps, wall, wall > 0.0 ? double(particle_steps) / wall : 0.0);
    for (const std::string& w : a.warnings) fmt::print("warning             {}\n", w);
    fmt::print("wrote               {}, {}{}\n", (dir / "pulse.json").string(),
               (dir / "signals.csv").string(),
               figures ? fmt::format(", {}/seismogram.png, {}/dispersion.png", (dir / "figures").string(),
                                     (dir / "figures").string())
                       : "");
  }
};

}  // namespace

std::unique_ptr<Command> make_pulse_command() { return std::make_unique<PulseCommand>(); }

}  // namespace packwave::cli
