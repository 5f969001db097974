// packwave command line: a thin layer over the library. It parses options,
// loads configurations and packings, runs, prints (the library never does), and
// maps errors to exit codes:
//   0 success; 1 a run ended without reaching equilibrium or with numerical
//   trouble (its last state is still written); 2 bad input; 3 a file could not
//   be written.
#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <sstream>

#include "analysis/packing_stats.hpp"
#include "config/config.hpp"
#include "config/setup.hpp"
#include "elasticity/stiffness.hpp"
#include "elasticity/strain_probe.hpp"
#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "io/json.hpp"
#include "io/lammps_data.hpp"
#include "io/state_file.hpp"
#include "io/vtk_writer.hpp"
#include "packwave/progress.hpp"
#include "packwave/study.hpp"
#include "protocols/compression.hpp"
#include "protocols/preparation.hpp"
#include "protocols/replicate.hpp"

namespace fs = std::filesystem;
using namespace packwave;

namespace {

struct Common {
  std::string config_path;
  int threads = 0;  // 0: from the configuration
  bool json = false;
};

Config load_common(const Common& c) {
  Config cfg = c.config_path.empty() ? Config{} : load_config(c.config_path);
  if (c.threads > 0) cfg.run.threads = c.threads;
  return cfg;
}

JsonObject stats_json(const PackingStats& s) {
  JsonObject o;
  o.add("grains", static_cast<long>(s.grains))
      .add("phi", s.phi)
      .add("pressure", s.pressure)
      .add("stress", s.stress)
      .add("contacts", static_cast<long>(s.contacts))
      .add("z", s.z)
      .add("z_star", s.z_star)
      .add("x0", s.x0)
      .add("sliding_fraction", s.sliding_fraction)
      .add("mean_normal_force", s.mean_normal_force)
      .add("contact_numbers", s.contact_numbers)
      .add("normal_force_histogram", s.normal_force_histogram)
      .add("fabric", s.fabric);
  return o;
}

void print_stats(const PackingStats& s) {
  fmt::print("grains              {}\n", s.grains);
  fmt::print("solid fraction Phi  {:.5f}\n", s.phi);
  fmt::print("pressure            {:.6g} Pa\n", s.pressure);
  fmt::print("stress (Pa)         [{:.4g} {:.4g} {:.4g}; {:.4g} {:.4g} {:.4g}; {:.4g} {:.4g} {:.4g}]\n",
             s.stress(0, 0), s.stress(0, 1), s.stress(0, 2), s.stress(1, 0), s.stress(1, 1),
             s.stress(1, 2), s.stress(2, 0), s.stress(2, 1), s.stress(2, 2));
  fmt::print("contacts            {} force-carrying\n", s.contacts);
  fmt::print("coordination z      {:.4f}  (z* = {:.4f} without rattlers, x0 = {:.4f})\n", s.z,
             s.z_star, s.x0);
  fmt::print("sliding contacts    {:.4f}\n", s.sliding_fraction);
  fmt::print("mean normal force   {:.6g} N\n", s.mean_normal_force);
}

std::string residual_text(const EquilibriumResiduals& r, const EquilibriumTolerances& t) {
  return fmt::format("force {:.2e}/{:.0e} torque {:.2e}/{:.0e} stress {:.2e}/{:.0e} kinetic {:.2e}/{:.0e}",
                     r.force, t.force, r.torque, t.torque, r.stress, t.stress, r.kinetic, t.kinetic);
}

JsonObject residual_json(const EquilibriumResiduals& r) {
  JsonObject o;
  o.add("force", r.force).add("torque", r.torque).add("stress", r.stress).add("kinetic", r.kinetic);
  return o;
}

void write_packing(const fs::path& out, const Simulation& sim) {
  const std::string ext = out.extension().string();
  if (ext == kStateExtension) save_state(out, sim);
  else if (ext == ".data" || ext == ".lmp") write_lammps_data(out, sim);
  else if (ext == ".vtu") write_vtk(out, sim);
  else
    throw InputError(fmt::format("{}: unknown output extension '{}' (expected {}, .data or .lmp "
                                 "for LAMMPS, .vtu for VTK)",
                                 out.string(), ext, kStateExtension));
}

/// The directory of an output file must exist before a run starts.
void check_output_path(const fs::path& out) {
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(parent))
    throw InputError(fmt::format("{}: the output directory {} does not exist", out.string(), parent.string()));
}

/// An exclusive lock on an output directory for the life of the command
/// (flock on DIR/.lock, released by the kernel when the process ends, even by
/// SIGKILL): two runs never write the same directory, e.g. a study restarted
/// while an orphaned child of the killed one still works on a sample.
class DirectoryLock {
 public:
  explicit DirectoryLock(const fs::path& dir) {
    const fs::path file = dir / ".lock";
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw IoError(fmt::format("{}: cannot open the lock file: {}", file.string(), std::strerror(errno)));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw IoError(fmt::format("{} is in use by another packwave process; wait for it or stop it", dir.string()));
    }
  }
  ~DirectoryLock() { ::close(fd_); }
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

// ---------------------------------------------------------------- commands

int cmd_config(bool defaults, const std::string& check) {
  if (!check.empty()) {
    const Config c = load_config(check);
    fmt::print("{}: valid\n{}", check, config_toml(c));
    return 0;
  }
  if (defaults) {
    fmt::print("{}", default_config_toml());
    return 0;
  }
  fmt::print("{}", config_toml(Config{}));
  return 0;
}

int cmd_info(const std::string& file, const Common& common) {
  const Config cfg = load_common(common);
  PackingFormat fmt_in;
  const Simulation sim = read_packing(file, cfg, static_cast<int>(cfg.run.threads), &fmt_in);
  const PackingStats s = packing_stats(sim);
  if (common.json) {
    JsonObject o = stats_json(s);
    o.add("file", file)
        .add("format", fmt_in == PackingFormat::State ? "packwave-state" : "lammps-data")
        .add("step", sim.step())
        .add("cell", sim.cell().matrix())
        .add("friction", sim.law().friction)
        .add("time_step", sim.integration().time_step)
        .add("skin", sim.integration().skin)
        .add("list_pairs", static_cast<long>(sim.neighbors().pairs().size()))
        .add("damping_ratio", sim.law().damping_ratio)
        .add("poisson_ratio", sim.law().poisson_ratio)
        .add("young_modulus", sim.material().young_modulus);
    fmt::print("{}\n", o.str());
  } else {
    fmt::print("file                {} ({})\n", file,
               fmt_in == PackingFormat::State ? "packwave state" : "LAMMPS data");
    fmt::print("step                {}\n", sim.step());
    print_stats(s);
  }
  return 0;
}

JsonObject moduli_json(const Moduli& m) {
  JsonObject o;
  o.add("status", moduli_status_name(m.status))
      .add("message", m.message)
      .add("B", m.bulk)
      .add("G", m.shear)
      .add_matrix("C", m.stiffness)
      .add("V_P", m.v_p)
      .add("V_S", m.v_s)
      .add("rho", m.density)
      .add("B_voigt", m.bulk_voigt)
      .add("G_voigt", m.shear_voigt)
      .add_matrix("C_voigt", m.affine_stiffness)
      .add("B_emt", m.bulk_emt)
      .add("G_emt", m.shear_emt)
      .add("floppy_modes", static_cast<long>(m.floppy_modes))
      .add("grains_in_network", static_cast<long>(m.grains))
      .add("removed_grains", static_cast<long>(m.removed_grains))
      .add("contacts_in_network", static_cast<long>(m.contacts))
      .add("unknowns", static_cast<long>(m.unknowns))
      .add("singular_grains", m.singular_grains)
      .add("regularized", m.regularized)
      .add("geometric_dropped", m.geometric_dropped)
      .add("residual", m.residual)
      .add("assembly_seconds", m.assembly_seconds)
      .add("factor_seconds", m.factor_seconds)
      .add("solve_seconds", m.solve_seconds);
  return o;
}

struct ModuliOptions {
  std::string file;
  bool probe = false;
  bool no_geometric = false;
  bool no_tangential = false;
};

int cmd_moduli(const ModuliOptions& o, const Common& common) {
  Config cfg = load_common(common);
  if (o.no_geometric) cfg.elasticity.stiffness.geometric = false;
  if (o.no_tangential) cfg.elasticity.stiffness.tangential = false;
  PackingFormat fmt_in;
  const Simulation sim = read_packing(o.file, cfg, static_cast<int>(cfg.run.threads), &fmt_in);
  const PackingStats s = packing_stats(sim);
  const Moduli m = compute_moduli(sim, stiffness_options(cfg));
  std::optional<StrainProbeResult> probe;
  if (o.probe && m.status == ModuliStatus::Ok) probe = strain_probe_moduli(sim, probe_params(cfg));
  if (common.json) {
    JsonObject j = moduli_json(m);
    j.add("file", o.file).add("pressure", s.pressure).add("phi", s.phi).add("z", s.z).add("z_star", s.z_star)
        .add("geometric", cfg.elasticity.stiffness.geometric).add("tangential", cfg.elasticity.stiffness.tangential);
    if (probe) {
      JsonObject p;
      p.add("converged", probe->converged)
          .add("message", probe->message)
          .add("B", bulk_modulus_of(probe->stiffness))
          .add("G", shear_modulus_of(probe->stiffness))
          .add_matrix("C", probe->stiffness)
          .add("strain", cfg.elasticity.probe.strain)
          .add("steps", probe->steps);
      j.add("probe", p);
    }
    fmt::print("{}\n", j.str());
  } else {
    fmt::print("file                {}\n", o.file);
    fmt::print("pressure            {:.6g} Pa   Phi {:.5f}   z* {:.4f}\n", s.pressure, s.phi, s.z_star);
    fmt::print("status              {}{}\n", moduli_status_name(m.status), m.message.empty() ? "" : ": " + m.message);
    if (m.status == ModuliStatus::Ok) {
      fmt::print("bulk modulus B      {:.6g} Pa   (Voigt {:.6g}, EMT {:.6g})\n", m.bulk, m.bulk_voigt, m.bulk_emt);
      fmt::print("shear modulus G     {:.6g} Pa   (Voigt {:.6g}, EMT {:.6g})\n", m.shear, m.shear_voigt, m.shear_emt);
      fmt::print("density rho         {:.6g} kg/m^3\n", m.density);
      fmt::print("V_P, V_S            {:.2f} m/s, {:.2f} m/s\n", m.v_p, m.v_s);
      fmt::print("C (Pa)\n");
      for (int r = 0; r < 6; ++r)
        fmt::print("  {:>12.5g} {:>12.5g} {:>12.5g} {:>12.5g} {:>12.5g} {:>12.5g}\n", m.stiffness(r, 0),
                   m.stiffness(r, 1), m.stiffness(r, 2), m.stiffness(r, 3), m.stiffness(r, 4), m.stiffness(r, 5));
    }
    fmt::print("network             {} grains ({} left out), {} contacts, {} unknowns, {} floppy modes\n", m.grains,
               m.removed_grains, m.contacts, m.unknowns, m.floppy_modes);
    fmt::print("solve               {:.3f} s, relative residual {:.2e}\n", m.solve_seconds, m.residual);
    if (probe)
      fmt::print("strain probes       B {:.6g} Pa, G {:.6g} Pa ({}, {} steps){}\n", bulk_modulus_of(probe->stiffness),
                 shear_modulus_of(probe->stiffness), probe->converged ? "converged" : "NOT converged", probe->steps,
                 probe->message.empty() ? "" : ": " + probe->message);
  }
  if (m.status != ModuliStatus::Ok) {
    std::fprintf(stderr, "packwave: no moduli for %s: %s\n", o.file.c_str(), m.message.c_str());
    return 1;
  }
  if (probe && !probe->converged) return 1;
  return 0;
}

struct RunOptions {
  std::string file;
  long steps = 0;
  std::string output;
  std::optional<double> friction;
  std::optional<double> dt;
  std::optional<double> pressure;
  std::optional<double> strain_rate;
  std::string axis_control;
  long checkpoint_interval = 0;
};

/// The whole of `text` as a finite number, or nothing.
std::optional<double> parse_number(const std::string& text) {
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

CellDrive parse_axis_control(const std::string& spec, CellDrive base) {
  std::stringstream ss(spec);
  std::string item;
  int axis = 0;
  while (std::getline(ss, item, ',')) {
    if (axis > 2) throw InputError("--axis-control: at most three comma-separated entries (x,y,z)");
    const auto colon = item.find(':');
    if (colon == std::string::npos)
      throw InputError(fmt::format("--axis-control: entry '{}' must be stress:VALUE_Pa or strain:RATE_per_s", item));
    const std::string kind = item.substr(0, colon);
    const std::optional<double> parsed = parse_number(item.substr(colon + 1));
    if (!parsed) throw InputError(fmt::format("--axis-control: '{}' is not a number", item.substr(colon + 1)));
    const double value = *parsed;
    if (kind == "stress") {
      base.mode[axis] = AxisControl::Stress;
      base.target_stress[axis] = value;
    } else if (kind == "strain") {
      base.mode[axis] = AxisControl::Strain;
      base.prescribed_rate(axis, axis) = value;
    } else {
      throw InputError(fmt::format("--axis-control: kind '{}' must be 'stress' or 'strain'", kind));
    }
    ++axis;
  }
  if (axis != 3) throw InputError("--axis-control needs three entries, for x, y and z");
  return base;
}

int cmd_run(const RunOptions& o, const Common& common) {
  const Config cfg = load_common(common);
  check_output_path(o.output);
  Simulation sim = read_packing(o.file, cfg, static_cast<int>(cfg.run.threads));
  if (o.friction) sim.set_friction(*o.friction, false);
  if (o.dt) sim.set_time_step(*o.dt);
  CellControl control = sim.control();
  control.law = cfg.cell.law;
  if (o.pressure) {
    control.drive.mode = {AxisControl::Stress, AxisControl::Stress, AxisControl::Stress};
    control.drive.target_stress = Vec3::Constant(*o.pressure);
  }
  if (o.strain_rate) {
    control.drive.mode = {AxisControl::Strain, AxisControl::Strain, AxisControl::Strain};
    control.drive.prescribed_rate = Mat3::Identity() * *o.strain_rate;
  }
  if (!o.axis_control.empty()) control.drive = parse_axis_control(o.axis_control, control.drive);
  sim.set_control(control);

  cli::Progress progress(common.json);
  const long start_step = sim.step();
  RunObserver obs;
  obs.interval = std::max<long>(1, std::min<long>(cfg.run.progress_interval, o.steps));
  obs.callback = [&](const Simulation& s) {
    const long done = s.step() - start_step;
    const double el = progress.elapsed_seconds();
    const double rate = done / std::max(el, 1e-9);
    progress.update(fmt::format("step {}/{}  P {:.4g} Pa  Phi {:.4f}  {:.3g} steps/s  ETA {:.0f} s", done,
                                o.steps, s.pressure(), s.solid_fraction(), rate,
                                (o.steps - done) / std::max(rate, 1e-9)));
    if (o.checkpoint_interval > 0 && done % o.checkpoint_interval == 0) write_packing(o.output, s);
    return true;
  };
  const auto t0 = std::chrono::steady_clock::now();
  const RunReport rep = sim.run(o.steps, &obs);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.finish();
  write_packing(o.output, sim);
  const double pss = double(rep.steps) * sim.grains().size() / std::max(wall, 1e-12);
  if (common.json) {
    JsonObject j;
    j.add("steps", rep.steps)
        .add("wall_seconds", wall)
        .add("particle_steps_per_second", pss)
        .add("particle_steps_per_second_per_thread", pss / sim.threads())
        .add("threads", sim.threads())
        .add("grains", static_cast<long>(sim.grains().size()))
        .add("engine_bytes_per_grain", double(sim.memory_bytes()) / double(std::max<Index>(1, sim.grains().size())))
        .add("pressure", sim.pressure())
        .add("stress", sim.stress())
        .add("phi", sim.solid_fraction())
        .add("time_step", sim.integration().time_step)
        .add("status", rep.status == RunStatus::NumericalTrouble ? "numerical_trouble" : "completed")
        .add("message", rep.message)
        .add("output", o.output);
    fmt::print("{}\n", j.str());
  } else {
    fmt::print("advanced {} steps in {:.3f} s ({:.3g} particle-steps/s on {} thread(s))\n", rep.steps,
               wall, pss, sim.threads());
    fmt::print("pressure {:.6g} Pa, Phi {:.5f}; wrote {}\n", sim.pressure(), sim.solid_fraction(), o.output);
  }
  if (rep.status == RunStatus::NumericalTrouble) {
    std::fprintf(stderr, "packwave: numerical trouble: %s\n", rep.message.c_str());
    return 1;
  }
  return 0;
}

struct PrepareOptions {
  std::string protocol = "A";
  std::optional<long> grains;
  std::optional<long> seed;
  std::optional<double> pressure;
  std::string output;
  std::string from;
  bool resume = false;
};

int cmd_prepare(const PrepareOptions& o, const Common& common) {
  Config cfg = load_common(common);
  if (o.grains) cfg.preparation.grains = *o.grains;
  if (o.seed) cfg.preparation.seed = *o.seed;
  if (o.pressure) {
    if (!(*o.pressure > 0.0)) throw InputError("--pressure must be positive (Pa)");
    cfg.preparation.pressure = *o.pressure;
  }
  const Protocol protocol = parse_protocol(o.protocol);
  if (cfg.preparation.grains < 2) throw InputError("--grains must be at least 2");
  fs::create_directories(o.output);
  const DirectoryLock lock(o.output);

  const PreparationPlan plan = preparation_plan(cfg, protocol);
  if (!o.from.empty() && protocol != Protocol::C)
    throw InputError("--from: only procedure C starts from an existing (A) state");
  const fs::path dir(o.output);
  const fs::path ckpt_state = dir / (std::string("checkpoint") + kStateExtension);
  const fs::path ckpt_info = dir / "checkpoint.txt";
  PreparationStart start;
  std::optional<Simulation> loaded;
  long first_step = 0;  // step counter when the procedure began (C: that of its A state)
  if (o.resume && fs::exists(ckpt_state) && fs::exists(ckpt_info)) {
    // checkpoint.txt: "<protocol> <stage number> <step> [<first step of the procedure>]"
    std::istringstream in(read_file(ckpt_info));
    std::string proto;
    int stage = -1;
    long step = -1;
    if (!(in >> proto >> stage >> step) || stage < 0 || stage > 2)
      throw InputError(ckpt_info.string() + ": malformed checkpoint record (expected '<protocol> <stage 0-2> <step>')");
    if (!(in >> first_step)) first_step = -1;  // written by an older packwave: unknown
    if (proto != o.protocol)
      throw InputError(fmt::format("{}: the checkpoint is of procedure {}, not {}", ckpt_info.string(), proto, o.protocol));
    loaded.emplace(read_packing(ckpt_state, cfg, static_cast<int>(cfg.run.threads)));
    start = {static_cast<PreparationStage>(stage), true};
    if (!common.json) fmt::print("resuming procedure {} at step {} ({})\n", proto, step, stage_name(start.stage));
  } else if (o.resume && fs::exists(dir / "summary.json") && fs::exists(dir / (std::string("state") + kStateExtension))) {
    if (!common.json) fmt::print("{}: already complete (summary.json present)\n", dir.string());
    return 0;
  } else if (!o.from.empty()) {
    loaded.emplace(read_packing(o.from, cfg, static_cast<int>(cfg.run.threads)));
    if (loaded->law().friction != 0.0)
      throw InputError(o.from + ": --from needs a frictionless (procedure A) state, this one has friction " +
                       fmt::format("{}", loaded->law().friction));
    start = {PreparationStage::Mixing, false};
    first_step = loaded->step();
  }
  Simulation sim = loaded ? std::move(*loaded) : make_gas_simulation(cfg, assembly_friction(plan));
  sim.set_threads(static_cast<int>(cfg.run.threads));

  const EquilibriumTolerances& tol = plan.settings.compression.tolerances;
  cli::Progress progress(common.json);
  long last_step = sim.step();
  long last_checkpoint = sim.step();
  auto last_time = std::chrono::steady_clock::now();
  double rate = 0.0;
  const PreparationProgress cb = [&](PreparationStage stage, const Simulation& s, const EquilibriumResiduals& r) {
    const auto now = std::chrono::steady_clock::now();
    const double dtw = std::chrono::duration<double>(now - last_time).count();
    if (dtw > 0.5) {
      rate = (s.step() - last_step) / dtw;
      last_step = s.step();
      last_time = now;
    }
    // Checkpoints during compressions (the mixing of C restarts from its A state).
    if (cfg.run.checkpoint_interval > 0 && stage != PreparationStage::Mixing &&
        s.step() - last_checkpoint >= cfg.run.checkpoint_interval) {
      save_state(ckpt_state, s);
      write_file_atomically(ckpt_info,
                            fmt::format("{} {} {} {}\n", o.protocol, static_cast<int>(stage), s.step(), first_step));
      last_checkpoint = s.step();
    }
    progress.update(fmt::format("{} {}  step {}  P {:.4g} Pa  Phi {:.4f}  worst residual/tol {:.3g} "
                                "(force {:.2e}/{:.0e})  {:.3g} steps/s",
                                o.protocol, stage_name(stage), s.step(), s.pressure(), s.solid_fraction(),
                                r.worst_ratio(tol), r.force, tol.force, rate));
    return true;
  };
  const auto t0 = std::chrono::steady_clock::now();
  const PreparationOutcome out = prepare_packing(sim, plan, cb, start);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.finish();

  const fs::path state_path = fs::path(o.output) / (std::string("state") + kStateExtension);
  save_state(state_path, sim);
  const PackingStats s = packing_stats(sim);
  JsonObject j = stats_json(s);
  j.add("protocol", o.protocol)
      .add("seed", static_cast<long>(cfg.preparation.seed))
      .add("target_pressure", cfg.preparation.pressure)
      .add("equilibrium", out.equilibrium)
      .add("residuals", residual_json(out.residuals))
      .add("steps", first_step >= 0 ? sim.step() - first_step : out.steps)
      .add("steps_this_run", out.steps)
      .add("resumed", start.resumed)
      .add("wall_seconds", wall)
      .add("threads", sim.threads())
      .add("time_step", plan.settings.time_step)
      .add("state", state_path.string());
  if (out.mixing) {
    JsonObject m;
    m.add("contacts_after_dilation", static_cast<long>(out.mixing->contacts_after_dilation))
        .add("msd", out.mixing->msd)
        .add("reached", out.mixing->reached)
        .add("plateau", out.mixing->plateau)
        .add("steps", out.mixing->steps)
        .add("time_step", out.mixing->time_step);
    j.add("mixing", m);
  }
  if (!out.equilibrium) j.add("failed_stage", out.failed_stage);
  write_file_atomically(fs::path(o.output) / "summary.json", j.str() + "\n");
  if (out.equilibrium) {  // the checkpoint is no longer needed
    fs::remove(ckpt_state);
    fs::remove(ckpt_info);
  }
  if (common.json) {
    fmt::print("{}\n", j.str());
  } else {
    fmt::print("protocol {} (assembly friction {}), {} grains, seed {}, P0 = {:.4g} Pa\n", o.protocol,
               assembly_friction(plan), s.grains, cfg.preparation.seed, cfg.preparation.pressure);
    if (out.mixing)
      fmt::print("mixing              {} steps, mean square displacement {:.3g} a^2 (target {}{}), {} "
                 "contacts after dilation\n",
                 out.mixing->steps, out.mixing->msd, plan.mixing.msd_target,
                 out.mixing->reached ? ", reached" : (out.mixing->plateau ? ", levelled off" : ", budget spent"),
                 out.mixing->contacts_after_dilation);
    print_stats(s);
    fmt::print("equilibrium         {}  ({})\n", out.equilibrium ? "yes" : "NO", residual_text(out.residuals, tol));
    fmt::print("steps               {} in {:.2f} s\n", out.steps, wall);
    fmt::print("wrote               {} and {}\n", state_path.string(), (fs::path(o.output) / "summary.json").string());
  }
  if (out.status == RunStatus::NumericalTrouble) {
    std::fprintf(stderr, "packwave: numerical trouble in %s: %s\n", out.failed_stage.c_str(), out.message.c_str());
    return 1;
  }
  if (!out.equilibrium) {
    std::fprintf(stderr, "packwave: no equilibrium in %s within the step budget: %s\n", out.failed_stage.c_str(),
                 residual_text(out.residuals, tol).c_str());
    return 1;
  }
  if (out.mixing && !out.mixing->reached)
    std::fprintf(stderr, "packwave: note: the mixing ended %s at a mean square displacement of %.3g a^2 "
                 "(target %.3g)\n", out.mixing->plateau ? "on a plateau" : "at mixing.max_steps",
                 out.mixing->msd, plan.mixing.msd_target);
  return 0;
}

struct CompressOptions {
  std::string file;
  std::string pressures;
  bool cycle = false;
  std::string output;
  bool resume = false;
  bool no_moduli = false;
};

std::vector<double> parse_pressures(const std::string& text) {
  if (text.empty()) return paper_pressures();
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const std::optional<double> v = parse_number(item);
    if (!v || !(*v > 0.0))
      throw InputError(fmt::format("--pressures: '{}' is not a positive number of pascals", item));
    out.push_back(*v);
  }
  if (out.empty()) throw InputError("--pressures: give at least one pressure (Pa), comma-separated");
  return out;
}

const char* kPathColumns =
    "index,branch,target_pressure,pressure,phi,z,z_star,x0,sliding_fraction,mean_normal_force,"
    "fabric_xx,fabric_yy,fabric_zz,equilibrium,steps,wall_seconds,residual_force,residual_torque,"
    "residual_stress,residual_kinetic,B,G,V_P,V_S,rho,B_voigt,G_voigt,B_emt,G_emt,floppy_modes,"
    "moduli_status,moduli_seconds,contact_numbers,state";

/// One row of the path table; `moduli` is empty with --no-moduli.
std::string path_row(const PathResult& r, const std::optional<Moduli>& moduli, const std::string& state) {
  const PackingStats& s = r.stats;
  const EquilibriumResiduals& q = r.outcome.residuals;
  std::string counts;
  for (size_t k = 0; k < s.contact_numbers.size(); ++k) counts += fmt::format("{}{}", k ? ";" : "", s.contact_numbers[k]);
  std::string mod = ",,,,,,,,,,skipped,";
  if (moduli) {
    const Moduli& m = *moduli;
    mod = fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{},{:.3f}", m.bulk, m.shear,
                      m.v_p, m.v_s, m.density, m.bulk_voigt, m.shear_voigt, m.bulk_emt, m.shear_emt, m.floppy_modes,
                      moduli_status_name(m.status), m.solve_seconds);
  }
  return fmt::format("{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{},{:.4f},{:.4g},{:.4g},{:.4g},{:.4g},{},{},{}",
                     r.point.index, r.point.unloading ? "unloading" : "loading", r.point.pressure, s.pressure,
                     s.phi, s.z, s.z_star, s.x0, s.sliding_fraction, s.mean_normal_force, s.fabric(0, 0),
                     s.fabric(1, 1), s.fabric(2, 2), r.outcome.equilibrium ? "true" : "false", r.outcome.steps,
                     r.wall_seconds, q.force, q.torque, q.stress, q.kinetic, mod, counts, state);
}

int cmd_compress(const CompressOptions& o, const Common& common) {
  const Config cfg = load_common(common);
  const std::vector<PathPoint> points = path_points(parse_pressures(o.pressures), o.cycle);
  const fs::path dir(o.output);
  const fs::path table = dir / "path.csv";
  std::vector<std::string> rows;
  size_t first = 0;
  std::optional<Simulation> sim;
  if (o.resume && fs::exists(table)) {
    std::istringstream in(read_file(table));
    std::string line;
    std::getline(in, line);
    if (line != kPathColumns) throw InputError(table.string() + ": not a packwave path table (header differs)");
    while (std::getline(in, line))
      if (!line.empty()) rows.push_back(line);
    for (size_t k = 0; k < rows.size(); ++k) {
      const auto c1 = rows[k].find(','), c2 = rows[k].find(',', c1 + 1), c3 = rows[k].find(',', c2 + 1);
      const std::optional<double> target = parse_number(rows[k].substr(c2 + 1, c3 - c2 - 1));
      if (!target)
        throw InputError(fmt::format("{}:{}: expected the target pressure in column 3", table.string(), k + 2));
      const double p = *target;
      if (k >= points.size() || std::abs(p - points[k].pressure) > 1e-6 * points[k].pressure)
        throw InputError(fmt::format("{}:{}: the table does not follow the requested pressures; use another --output",
                                     table.string(), k + 2));
      if (rows[k].find(",false,") != std::string::npos)
        throw InputError(fmt::format("{}:{}: this step did not reach equilibrium; nothing to resume", table.string(), k + 2));
    }
    if (!rows.empty()) {
      first = rows.size();
      const std::string state = rows.back().substr(rows.back().rfind(',') + 1);
      sim.emplace(read_packing(dir / state, cfg, static_cast<int>(cfg.run.threads)));
    }
  }
  if (!sim) {
    sim.emplace(read_packing(o.file, cfg, static_cast<int>(cfg.run.threads)));
    // Loaded states carry mu = 0.3; assemblies with less friction (A, B) start
    // every contact at F_T = 0 (MODEL.md sections 2 and 5).
    if (sim->law().friction != cfg.contact.friction) sim->set_friction(cfg.contact.friction, true);
  }
  fs::create_directories(dir);
  const DirectoryLock lock(dir);
  const double r_min = *std::min_element(sim->grains().radius.begin(), sim->grains().radius.end());
  cli::Progress progress(common.json);
  const bool ok = follow_pressure_path(
      *sim, points, first, [&](double p) { return step_settings(cfg, r_min, p); },
      [&](const Simulation& s, const PathResult& r) {
        const std::string name = fmt::format("state_{:02d}_{:.3g}Pa{}", r.point.index, r.point.pressure, kStateExtension);
        save_state(dir / name, s);
        std::optional<Moduli> moduli;
        if (!o.no_moduli && r.outcome.equilibrium) moduli = compute_moduli(s, stiffness_options(cfg));
        rows.push_back(path_row(r, moduli, name));
        std::string text = std::string(kPathColumns) + "\n";
        for (const auto& row : rows) text += row + "\n";
        write_file_atomically(table, text);
        progress.finish();
        if (!common.json)
          fmt::print("{:>2} {:>9} P {:>10.4g} Pa  Phi {:.5f}  z* {:.4f}  x0 {:.4f}  equilibrium {}  {} steps  {:.1f} s{}\n",
                     r.point.index, r.point.unloading ? "unloading" : "loading", r.stats.pressure, r.stats.phi,
                     r.stats.z_star, r.stats.x0, r.outcome.equilibrium ? "yes" : "NO", r.outcome.steps, r.wall_seconds,
                     moduli ? (moduli->status == ModuliStatus::Ok
                                   ? fmt::format("  B {:.4g} G {:.4g} Pa  V_P {:.1f} V_S {:.1f} m/s", moduli->bulk,
                                                 moduli->shear, moduli->v_p, moduli->v_s)
                                   : fmt::format("  moduli: {}", moduli->message))
                            : std::string());
        return true;
      },
      [&](const Simulation& s, const EquilibriumResiduals& r) {
        progress.update(fmt::format("step {}  P {:.4g} Pa  Phi {:.4f}  worst residual/tol {:.3g}", s.step(),
                                    s.pressure(), s.solid_fraction(), r.worst_ratio(cfg.equilibrium)));
        return true;
      });
  progress.finish();
  if (common.json) fmt::print("{{\n  \"table\": {},\n  \"completed\": {}\n}}\n", JsonObject::quote(table.string()), ok);
  else fmt::print("wrote {}\n", table.string());
  if (!ok) {
    std::fprintf(stderr, "packwave: the path stopped at a step without equilibrium (see %s)\n", table.c_str());
    return 1;
  }
  return 0;
}

int cmd_convert(const std::string& in, const std::string& out, const std::vector<int>& times,
                const Common& common) {
  const Config cfg = load_common(common);
  check_output_path(out);
  const int threads = static_cast<int>(cfg.run.threads);
  Simulation sim = read_packing(in, cfg, threads);
  if (!times.empty()) {
    const std::array<int, 3> k = times.size() == 1 ? std::array<int, 3>{times[0], times[0], times[0]}
                                                   : std::array<int, 3>{times[0], times[1], times[2]};
    sim = replicate(sim, k, threads);
  }
  write_packing(out, sim);
  if (!common.json) fmt::print("wrote {} ({} grains)\n", out, sim.grains().size());
  return 0;
}

void add_common(CLI::App* app, Common& c, bool with_json = true) {
  app->add_option("--config", c.config_path, "TOML configuration file (see 'packwave config --defaults')")
      ->check(CLI::ExistingFile);
  app->add_option("--threads", c.threads, "OpenMP threads (default: run.threads of the configuration)")
      ->check(CLI::Range(1, 1024));
  if (with_json) app->add_flag("--json", c.json, "print machine-readable JSON");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"packwave: model granular packings prepared like laboratory ones, and the sound "
               "speeds they carry\n(Agnolin, Roux, Massaad, Jia, Mills, Powders & Grains 2005)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "packwave 0.1.0");

  Common common;
  bool defaults = false;
  std::string check;
  auto* c_config = app.add_subcommand("config", "print the configuration (defaults with --defaults) or check a file");
  c_config->add_flag("--defaults", defaults, "print the commented default configuration");
  c_config->add_option("--check", check, "validate a configuration file and print its values")
      ->check(CLI::ExistingFile);

  std::string info_file;
  auto* c_info = app.add_subcommand("info", "summarise a packing (state file or LAMMPS data file)");
  c_info->add_option("FILE", info_file, "packwave state (.pwstate) or LAMMPS data file (atom_style sphere)")
      ->required()
      ->check(CLI::ExistingFile);
  add_common(c_info, common);

  RunOptions ro;
  auto* c_run = app.add_subcommand("run", "advance a packing by plain dynamics");
  c_run->add_option("FILE", ro.file, "input packing (state or LAMMPS data file)")->required()->check(CLI::ExistingFile);
  c_run->add_option("--steps", ro.steps, "number of time steps")->required()->check(CLI::Range(0L, 1L << 50));
  c_run->add_option("--output", ro.output, "output packing (.pwstate, .data/.lmp, .vtu)")->required();
  c_run->add_option("--friction", ro.friction, "set the friction coefficient mu")->check(CLI::Range(0.0, 100.0));
  c_run->add_option("--dt", ro.dt, "time step [s]")->check(CLI::PositiveNumber);
  auto* o_p = c_run->add_option("--pressure", ro.pressure, "isotropic stress control at this pressure [Pa]");
  auto* o_s = c_run->add_option("--strain-rate", ro.strain_rate, "isotropic strain control at this rate [1/s]");
  auto* o_a = c_run->add_option("--axis-control", ro.axis_control,
                                "per-axis control, e.g. stress:1e4,stress:1e4,strain:-0.1 (x,y,z; Pa or 1/s)");
  o_p->excludes(o_s)->excludes(o_a);
  o_s->excludes(o_a);
  c_run->add_option("--checkpoint-interval", ro.checkpoint_interval,
                    "also write the output every N steps (atomically)")
      ->check(CLI::NonNegativeNumber);
  add_common(c_run, common);

  PrepareOptions po;
  auto* c_prep = app.add_subcommand("prepare", "assemble a packing from a granular gas and compress it to equilibrium");
  c_prep->add_option("--protocol", po.protocol,
                     "A (mu = 0), B (mu0 = 0.02), C (A, dilated, mixed, compressed with mu = 0.3) or D (mu = 0.3)")
      ->check(CLI::IsMember({"A", "B", "C", "D"}));
  c_prep->add_option("--grains", po.grains, "number of grains (default: preparation.grains)")->check(CLI::Range(2L, 100000000L));
  c_prep->add_option("--seed", po.seed, "random seed (default: preparation.seed)")->check(CLI::NonNegativeNumber);
  c_prep->add_option("--pressure", po.pressure, "assembly pressure P0 [Pa] (default: preparation.pressure)");
  c_prep->add_option("--output", po.output, "output directory (state.pwstate, summary.json)")->required();
  c_prep->add_option("--from", po.from, "procedure C only: start from this equilibrated A state")
      ->check(CLI::ExistingFile);
  c_prep->add_flag("--resume", po.resume,
                   "continue from DIR/checkpoint.pwstate (written every run.checkpoint_interval steps)");
  add_common(c_prep, common);

  CompressOptions co;
  auto* c_comp = app.add_subcommand("compress", "follow an isotropic pressure path from a state, each step to equilibrium");
  c_comp->add_option("STATE", co.file, "starting equilibrium state")->required()->check(CLI::ExistingFile);
  c_comp->add_option("--pressures", co.pressures,
                     "comma-separated pressures [Pa] (default: 1e4,3.16e4,...,1e8, the paper's half-decades)");
  c_comp->add_flag("--cycle", co.cycle, "come back down the same pressures after the last one");
  c_comp->add_option("--output", co.output, "output directory (path.csv, one state per pressure)")->required();
  c_comp->add_flag("--resume", co.resume, "continue a path from the last completed step in --output");
  c_comp->add_flag("--no-moduli", co.no_moduli, "do not compute the elastic moduli of each state (columns B ... left empty)");
  add_common(c_comp, common);

  ModuliOptions mo;
  auto* c_mod = app.add_subcommand("moduli", "elastic moduli and sound velocities of an equilibrium packing (stiffness matrix)");
  c_mod->add_option("FILE", mo.file, "packwave state (.pwstate) or LAMMPS data file of a packing in equilibrium")
      ->required()
      ->check(CLI::ExistingFile);
  c_mod->add_flag("--probe", mo.probe, "also measure the static moduli by strain probes in the dynamics (slow)");
  c_mod->add_flag("--no-geometric", mo.no_geometric, "leave out the geometric term of the pre-existing forces");
  c_mod->add_flag("--no-tangential", mo.no_tangential, "leave out the tangential stiffness K_T");
  add_common(c_mod, common);

  std::string study_file, study_out;
  int study_parallel = 0;
  bool study_report_only = false;
  auto* c_study = app.add_subcommand(
      "study", "the paper's study: prepare samples, compress them, moduli at every pressure, tables, figures, report");
  c_study->add_option("STUDY", study_file, "study file: a configuration with a [study] section (default: the "
                                           "embedded examples/quick.toml)")
      ->check(CLI::ExistingFile);
  c_study->add_option("--output", study_out, "output directory (run again with the same one to resume)")->required();
  c_study->add_option("--parallel", study_parallel, "samples run at once (default: study.parallel)")
      ->check(CLI::Range(1, 1024));
  c_study->add_flag("--report-only", study_report_only, "only gather the tables and the report of what is finished");
  c_study->add_flag("--json", common.json, "print a machine-readable summary at the end");

  std::string conv_in, conv_out;
  auto* c_conv = app.add_subcommand("convert", "convert a packing between state, LAMMPS data and VTK files");
  c_conv->add_option("INPUT", conv_in, "state or LAMMPS data file")->required()->check(CLI::ExistingFile);
  c_conv->add_option("OUTPUT", conv_out, "output; format from the extension: .pwstate, .data/.lmp, .vtu")->required();
  std::vector<int> conv_times;
  c_conv->add_option("--replicate", conv_times,
                     "repeat the periodic packing K or KX,KY,KZ times along the cell vectors (contacts and "
                     "their history copied; grains renumbered along a Morton curve)")
      ->delimiter(',')
      ->expected(1, 3)
      ->check(CLI::Range(1, 1000));
  add_common(c_conv, common, false);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (c_config->parsed()) return cmd_config(defaults, check);
    if (c_info->parsed()) return cmd_info(info_file, common);
    if (c_run->parsed()) return cmd_run(ro, common);
    if (c_prep->parsed()) return cmd_prepare(po, common);
    if (c_conv->parsed()) {
      if (conv_times.size() == 2) throw InputError("convert --replicate: give K or KX,KY,KZ, got two numbers");
      return cmd_convert(conv_in, conv_out, conv_times, common);
    }
    if (c_comp->parsed()) return cmd_compress(co, common);
    if (c_mod->parsed()) return cmd_moduli(mo, common);
    if (c_study->parsed()) return cli::cmd_study(study_file, study_out, study_parallel, study_report_only, common.json);
  } catch (const InputErrors& e) {
    for (const auto& m : e.messages()) std::fprintf(stderr, "packwave: error: %s\n", m.c_str());
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "packwave: error: %s\n", e.what());
    return 2;
  } catch (const IoError& e) {
    std::fprintf(stderr, "packwave: I/O error: %s\n", e.what());
    return 3;
  } catch (const std::filesystem::filesystem_error& e) {
    std::fprintf(stderr, "packwave: I/O error: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {  // a bug: say so rather than abort
    std::fprintf(stderr, "packwave: internal error: %s\n", e.what());
    return 4;
  }
  return 0;
}
