// `packwave pulse STATE`: the laboratory's measurement in the dynamics, a pulse
// sent along one axis of the sample and recorded at receivers (wave/pulse.hpp,
// docs/physics.md section 11): DIR/signals.csv, DIR/pulse.json and the figures
// of the embedded scripts/pulse_figures.py.
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "config/setup.hpp"
#include "io/atomic_file.hpp"
#include "io/directory_lock.hpp"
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
        ->check(one_of({"P", "S"}));
    sub_->add_option("--output", output, "output directory (signals.csv, pulse.json, figures/)")->required();
    sub_->add_option("--copies", copies,
                     "the sample repeated K times along the axis (default: a path of at least pulse.min_path "
                     "diameters)")
        ->check(integer_in(1, 1000));
    sub_->add_option("--wavelength", wavelength,
                     "dominant wavelength in mean grain diameters (default pulse.wavelength, 20); the "
                     "frequency follows from the stiffness-matrix speed")
        ->check(number_in(2.0, 1e6, "diameters"));
    sub_->add_option("--signal", signal, "source wavelet, ricker or sine-burst (default pulse.signal)")
        ->check(one_of({"ricker", "sine-burst"}));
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
    const Config cfg = load_common(common);
    PulseParams p = cfg.pulse;
    p.axis = axis[0] - 'x';
    p.wave = wave == "S" ? WaveType::S : WaveType::P;
    p.copies = copies;
    if (sub_->count("--wavelength")) p.wavelength = wavelength;
    if (!signal.empty()) p.signal = signal == "sine-burst" ? SourceSignal::SineBurst : SourceSignal::Ricker;
    if (sub_->count("--amplitude")) p.amplitude = amplitude;
    if (damping >= 0.0) p.damping_ratio = damping;
    if (receivers > 0) p.receivers = receivers;
    p.duration = duration;
    if (single) p.inverted_pair = false;
    p.threads = static_cast<int>(cfg.run.threads);
    check_output_path(output);
    const Simulation sim = read_packing(file, cfg, std::max(1, p.threads));
    if (!allow_unrelaxed) {
      const double pressure = sim.pressure();
      if (!(pressure > 0.0))
        throw InputError(
            fmt::format("{}: the packing carries no pressure ({:.3g} Pa); a pulse needs a loaded "
                        "sample (or --allow-unrelaxed)",
                        file, pressure));
      const EquilibriumResiduals r = equilibrium_residuals(sim, pressure);
      if (!r.satisfied(cfg.equilibrium))
        throw InputError(
            fmt::format("{}: not in equilibrium (worst residual {:.3g} x its tolerance): relax it "
                        "(packwave compress) or pass --allow-unrelaxed",
                        file, r.worst_ratio(cfg.equilibrium)));
    }
    Progress progress(common.json);
    const auto start = std::chrono::steady_clock::now();
    const PulseRecord rec = run_pulse(sim, p, [&](double fraction) {
      progress.update(fmt::format("pulse {:.0f}%", 100.0 * fraction));
      return true;
    });
    progress.finish();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const PulseAnalysis a = analyse_pulse(rec, p);
    Json j = pulse_json(rec, a, p);
    j["state"] = file;
    j["wall_seconds"] = wall;
    const long particle_steps = rec.grains * rec.steps * (p.inverted_pair ? 2 : 1);
    j["particle_steps_per_second"] = wall > 0.0 ? double(particle_steps) / wall : 0.0;
    j["threads"] = sim.threads();

    const fs::path dir(output);
    fs::create_directories(dir);
    const DirectoryLock lock(dir);
    if (rec.status == PulseStatus::Ok)
      write_file_atomically(dir / "signals.csv", pulse_signals_csv(rec.traces));
    write_file_atomically(dir / "pulse.json", j.dump(2) + "\n");
    int plot_rc = 0;
    if (rec.status == PulseStatus::Ok && !no_figures) {
      write_file_atomically(dir / "pulse_figures.py", embedded_pulse_script());
      const std::string python = "/usr/bin/python3";
      plot_rc = fs::exists(python)
                    ? *wait_child(spawn_child({python, (dir / "pulse_figures.py").string(), dir.string()},
                                              (dir / "figures.log").string()),
                                  true)
                    : 127;
    }
    if (common.json) {
      print_json(j);
    } else {
      print_text(rec, a, p, wall, particle_steps, dir, plot_rc == 0 && !no_figures);
    }
    if (rec.status != PulseStatus::Ok) {
      std::fprintf(stderr, "packwave: the pulse did not complete (%s): %s\n", pulse_status_name(rec.status),
                   rec.message.c_str());
      return 1;
    }
    if (plot_rc != 0) {
      std::fprintf(stderr,
                   "packwave: the figures could not be made (%s; see %s): install python3-matplotlib "
                   "(scripts/bootstrap.sh does), or pass --no-figures\n",
                   plot_rc == 127 ? "no /usr/bin/python3" : "the figure script failed",
                   (dir / "figures.log").c_str());
      return 1;
    }
    return 0;
  }

  static void print_text(const PulseRecord& r, const PulseAnalysis& a, const PulseParams& p, double wall,
                         long particle_steps, const fs::path& dir, bool figures) {
    const double d = r.diameter;
    fmt::print("pulse               {} along {}, {} grains ({} copies of {:.2f} d), receivers to {:.1f} d\n",
               wave_name(p.wave), char('x' + p.axis), r.grains, r.copies, r.period_length / d,
               r.traces.distance.empty() ? 0.0 : r.traces.distance.back() / d);
    fmt::print("source              {}, f {:.4g} kHz, wavelength {:g} d, peak strain {:.3g}, zeta {:.3g}\n",
               source_signal_name(r.wavelet.kind), r.wavelet.frequency / 1e3, p.wavelength, p.amplitude,
               r.damping_ratio);
    if (r.status != PulseStatus::Ok) {
      fmt::print("status              {}: {}\n", pulse_status_name(r.status), r.message);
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
