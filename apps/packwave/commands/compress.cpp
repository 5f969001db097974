// `packwave compress STATE`: an isotropic pressure path (protocols/pressure_path.hpp),
// each step to equilibrium, its moduli, one row of DIR/path.csv (io/path_table.hpp)
// and one state per step; --resume continues after the last completed step.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include "config/setup.hpp"
#include "elasticity/christoffel.hpp"
#include "io/atomic_file.hpp"
#include "io/directory_lock.hpp"
#include "io/path_table.hpp"
#include "io/state_file.hpp"
#include "packwave/commands/commands.hpp"
#include "packwave/progress.hpp"

namespace packwave::cli {

namespace {

namespace fs = std::filesystem;

/// The cell's lengths |H e_a| [m].
Vec3 cell_lengths(const Simulation& s) {
  const Mat3& h = s.cell().matrix();
  return {h.col(0).norm(), h.col(1).norm(), h.col(2).norm()};
}

/// The measurements along the loading axis `axis` of a step: stresses,
/// cumulative strains from the initial lengths `l0`, K0, p, q, the anisotropy
/// of the fabric and of the forces, the orthotropic entries of C and the
/// Christoffel velocities along x and z.
void add_axial_columns(PathRow& row, const Simulation& s, const PackingStats& st,
                       const std::optional<Moduli>& moduli, const Vec3& l0, int axis) {
  const Mat3& sigma = s.stress();
  row.sigma_xx = sigma(0, 0);
  row.sigma_yy = sigma(1, 1);
  row.sigma_zz = sigma(2, 2);
  const Vec3 l = cell_lengths(s);
  row.eps_xx = (l0[0] - l[0]) / l0[0];
  row.eps_yy = (l0[1] - l[1]) / l0[1];
  row.eps_zz = (l0[2] - l[2]) / l0[2];
  const int b = (axis + 1) % 3, c = (axis + 2) % 3;
  const double lateral = 0.5 * (sigma(b, b) + sigma(c, c));
  row.K0 = sigma(axis, axis) != 0.0 ? lateral / sigma(axis, axis) : 0.0;
  row.p = sigma.trace() / 3.0;
  row.q = sigma(axis, axis) - lateral;
  row.fabric_anisotropy = st.fabric(axis, axis) - st.fabric.trace() / 3.0;
  row.force_anisotropy = st.force_fabric(axis, axis) - st.force_fabric.trace() / 3.0;
  if (!moduli || moduli->status != ModuliStatus::Ok) return;
  const Mat6& m = moduli->stiffness;
  row.C11 = m(0, 0), row.C22 = m(1, 1), row.C33 = m(2, 2), row.C12 = m(0, 1), row.C13 = m(0, 2),
  row.C23 = m(1, 2);
  row.C44 = m(3, 3), row.C55 = m(4, 4), row.C66 = m(5, 5);
  const WaveVelocities vx = wave_velocities(m, moduli->density, Vec3::UnitX());
  const WaveVelocities vz = wave_velocities(m, moduli->density, Vec3::UnitZ());
  row.V_P_x = vx.p, row.V_S_x = vx.s2, row.V_P_z = vz.p, row.V_S_z = vz.s2;
}

/// The row of a finished step; `moduli` is empty with --no-moduli.
PathRow path_row(const PathResult& r, const std::optional<Moduli>& moduli, const std::string& state) {
  const PackingStats& s = r.stats;
  const EquilibriumResiduals& q = r.outcome.residuals;
  PathRow row;
  row.index = r.point.index;
  row.unloading = r.point.unloading;
  row.target_pressure = r.point.pressure;
  row.pressure = s.pressure;
  row.phi = s.phi;
  row.z = s.z;
  row.z_star = s.z_star;
  row.x0 = s.x0;
  row.sliding_fraction = s.sliding_fraction;
  row.mean_normal_force = s.mean_normal_force;
  row.fabric_xx = s.fabric(0, 0);
  row.fabric_yy = s.fabric(1, 1);
  row.fabric_zz = s.fabric(2, 2);
  row.equilibrium = r.outcome.equilibrium;
  row.steps = r.outcome.steps;
  row.wall_seconds = r.wall_seconds;
  row.residual_force = q.force;
  row.residual_torque = q.torque;
  row.residual_stress = q.stress;
  row.residual_kinetic = q.kinetic;
  if (moduli) {
    const Moduli& m = *moduli;
    row.has_moduli = true;
    row.B = m.bulk;
    row.G = m.shear;
    row.V_P = m.v_p;
    row.V_S = m.v_s;
    row.rho = m.density;
    row.B_voigt = m.bulk_voigt;
    row.G_voigt = m.shear_voigt;
    row.B_emt = m.bulk_emt;
    row.G_emt = m.shear_emt;
    row.floppy_modes = m.floppy_modes;
    row.moduli_status = moduli_status_name(m.status);
    row.moduli_seconds = m.solve_seconds;
  }
  row.contact_numbers.assign(s.contact_numbers.begin(), s.contact_numbers.end());
  row.state = state;
  return row;
}

struct CompressCommand : Command {
  std::string file;
  std::vector<double> pressures;
  bool cycle = false;
  std::string output;
  bool resume = false;
  bool no_moduli = false;
  std::string path = "isotropic";
  std::string axis_name = "z";

  void add_to(CLI::App& app, Common& common) override {
    sub_ = app.add_subcommand("compress", "follow a loading path from a state, each step to equilibrium");
    sub_->add_option("STATE", file, "starting equilibrium state")->required()->check(existing_file());
    sub_->add_option(
            "--path", path,
            "isotropic (every axis at the pressure) or oedometric (the axial stress at the target, the "
            "lateral cell lengths fixed)")
        ->check(one_of({"isotropic", "oedometric"}));
    sub_->add_option("--axis", axis_name, "loading axis of an oedometric path (default z)")
        ->check(one_of({"x", "y", "z"}));
    sub_->add_option(
            "--pressures", pressures,
            "comma-separated pressures [Pa], isotropic or axial (default: 1e4,3.16e4,...,1e8, the paper's "
            "half-decades)")
        ->delimiter(',')
        ->check(positive_number("Pa"));
    sub_->add_flag("--cycle", cycle, "come back down the same pressures after the last one");
    sub_->add_option("--output", output, "output directory (path.csv, one state per pressure)")->required();
    sub_->add_flag("--resume", resume, "continue a path from the last completed step in --output");
    sub_->add_flag("--no-moduli", no_moduli,
                   "do not compute the elastic moduli of each state (columns B ... left empty)");
    add_common(sub_, common);
  }

  int run(const Common& common) override {
    const Config cfg = load_common(common);
    const int threads = static_cast<int>(cfg.run.threads);
    const std::vector<PathPoint> points =
        path_points(pressures.empty() ? paper_pressures() : pressures, cycle);
    const fs::path dir(output);
    const fs::path table = dir / "path.csv";
    const Loading loading = path == "oedometric" ? Loading::Oedometric : Loading::Isotropic;
    const int axis = axis_name[0] - 'x';
    std::vector<PathRow> rows;
    size_t first = 0;
    std::optional<Simulation> sim;
    Vec3 l0 = Vec3::Zero();  // the initial cell lengths, for the cumulative strains
    if (resume && fs::exists(table)) {
      rows = read_path_table(table);
      for (size_t k = 0; k < rows.size(); ++k) {
        if (k >= points.size() ||
            std::abs(rows[k].target_pressure - points[k].pressure) > 1e-6 * points[k].pressure)
          throw InputError(
              fmt::format("{}: data row {}: the table does not follow the requested pressures; use "
                          "another --output",
                          table.string(), k + 1));
        if (!rows[k].equilibrium)
          throw InputError(
              fmt::format("{}: data row {}: this step did not reach equilibrium; nothing to resume",
                          table.string(), k + 1));
      }
      if (!rows.empty()) {
        first = rows.size();
        StateMetadata meta;
        sim.emplace(load_state(dir / rows.back().state, threads, cfg.validation, &meta));
        if (meta.count("path.initial_lengths") == 0)
          throw InputError(
              fmt::format("{}: no path.initial_lengths in the state's metadata; use another --output",
                          (dir / rows.back().state).string()));
        std::istringstream in(meta["path.initial_lengths"]);
        in >> l0[0] >> l0[1] >> l0[2];
      }
    }
    if (!sim) {
      sim.emplace(read_packing(file, cfg, threads));
      // Loaded states carry mu = 0.3; assemblies with less friction (A, B) start
      // every contact at F_T = 0 (docs/physics.md, sections 2 and 5).
      if (sim->law().friction != cfg.contact.friction) sim->set_friction(cfg.contact.friction, true);
      l0 = cell_lengths(*sim);
    }
    const StateMetadata path_meta{
        {"path.loading", loading_name(loading)},
        {"path.axis", axis_name},
        {"path.initial_lengths", fmt::format("{:.17g} {:.17g} {:.17g}", l0[0], l0[1], l0[2])}};
    fs::create_directories(dir);
    const DirectoryLock lock(dir);
    const double r_min = *std::min_element(sim->grains().radius.begin(), sim->grains().radius.end());
    Progress progress(common.json);
    const bool ok = follow_pressure_path(
        *sim, loading, axis, points, first, [&](double p) { return step_settings(cfg, r_min, p); },
        [&](const Simulation& s, const PathResult& r) {
          const std::string name =
              fmt::format("state_{:02d}_{:.3g}Pa{}", r.point.index, r.point.pressure, kStateExtension);
          save_state(dir / name, s, path_meta);
          std::optional<Moduli> moduli;
          if (!no_moduli && r.outcome.equilibrium) moduli = compute_moduli(s, stiffness_options(cfg));
          rows.push_back(path_row(r, moduli, name));
          add_axial_columns(rows.back(), s, r.stats, moduli, l0, axis);
          write_file_atomically(table, format_path_table(rows));
          progress.finish();
          if (!common.json) print_step(r, moduli);
          return true;
        },
        [&](const Simulation& s, const EquilibriumResiduals& r) {
          progress.update(fmt::format("step {}  P {:.4g} Pa  Phi {:.4f}  worst residual/tol {:.3g}", s.step(),
                                      s.pressure(), s.solid_fraction(), r.worst_ratio(cfg.equilibrium)));
          return true;
        });
    progress.finish();
    if (common.json)
      print_json(Json{{"table", table.string()}, {"completed", ok}});
    else
      fmt::print("wrote {}\n", table.string());
    if (!ok) {
      std::fprintf(stderr, "packwave: the path stopped at a step without equilibrium (see %s)\n",
                   table.c_str());
      return 1;
    }
    return 0;
  }

  static void print_step(const PathResult& r, const std::optional<Moduli>& moduli) {
    std::string mod;
    if (moduli)
      mod = moduli->status == ModuliStatus::Ok
                ? fmt::format("  B {:.4g} G {:.4g} Pa  V_P {:.1f} V_S {:.1f} m/s", moduli->bulk,
                              moduli->shear, moduli->v_p, moduli->v_s)
                : fmt::format("  moduli: {}", moduli->message);
    fmt::print(
        "{:>2} {:>9} P {:>10.4g} Pa  Phi {:.5f}  z* {:.4f}  x0 {:.4f}  equilibrium {}  {} steps  {:.1f} "
        "s{}\n",
        r.point.index, r.point.unloading ? "unloading" : "loading", r.stats.pressure, r.stats.phi,
        r.stats.z_star, r.stats.x0, r.outcome.equilibrium ? "yes" : "NO", r.outcome.steps, r.wall_seconds,
        mod);
  }
};

}  // namespace

std::unique_ptr<Command> make_compress_command() { return std::make_unique<CompressCommand>(); }

}  // namespace packwave::cli
