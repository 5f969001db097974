// `packwave compress STATE`: a loading path (protocols/pressure_path.hpp:
// isotropic, oedometric or triaxial), each step to equilibrium, its moduli, one
// row of DIR/path.csv (io/path_table.hpp) and one state per step; --resume
// continues after the last completed step.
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

struct CompressCommand : Command {
  std::string file;
  std::vector<double> pressures;
  bool cycle = false;
  std::string output;
  bool resume = false;
  bool no_moduli = false;
  std::string path = "isotropic";
  std::string axis_name = "z";
  double axial_strain = 0.0;
  int strain_steps = 20;

  void add_to(CLI::App& app, Common& common) override {
    sub_ = app.add_subcommand("compress", "follow a loading path from a state, each step to equilibrium");
    sub_->add_option("STATE", file, "starting equilibrium state")->required()->check(existing_file());
    sub_->add_option(
            "--path", path,
            "isotropic (every axis at the pressure), oedometric (the axial stress at the target, the "
            "lateral cell lengths fixed) or triaxial (the lateral stresses at the one pressure, the axial "
            "strain in steps to --axial-strain)")
        ->check(one_of(enum_names<Loading>()));
    sub_->add_option("--axis", axis_name, "loading axis of an oedometric or triaxial path (default z)")
        ->check(one_of({"x", "y", "z"}));
    sub_->add_option("--axial-strain", axial_strain,
                     "triaxial: the final axial strain, compression positive (0 < E <= 0.5)")
        ->check(positive_number(""));
    sub_->add_option("--strain-steps", strain_steps,
                     "triaxial: the number of equal strain steps (default 20)")
        ->check(integer_in(1, 100000));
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

  /// The options a path needs and the ones it does not take (InputError, exit 2).
  void check_options() const {
    const bool triaxial = to_enum<Loading>(path) == Loading::Triaxial;
    const auto given = [&](const char* name) { return sub_->count(name) > 0; };
    if (triaxial) {
      if (pressures.size() != 1)
        throw InputError(
            "--path triaxial: expects one --pressures value, the lateral pressure P [Pa], e.g. --pressures "
            "1e5");
      if (!given("--axial-strain"))
        throw InputError("--path triaxial: expects --axial-strain E, the final axial strain (0 < E <= 0.5)");
      if (axial_strain > 0.5)
        throw InputError(fmt::format("--axial-strain: expects a number in (0, 0.5], got {}", axial_strain));
      if (cycle) throw InputError("--cycle: not a triaxial option (the path goes one way, in axial strain)");
    } else {
      for (const char* name : {"--axial-strain", "--strain-steps"})
        if (given(name)) throw InputError(fmt::format("{}: only with --path triaxial", name));
    }
    if (to_enum<Loading>(path) == Loading::Isotropic && given("--axis"))
      throw InputError("--axis: only with --path oedometric or triaxial");
  }

  int run(const Common& common) override {
    keep_freed_memory();  // a stiffness solve per point (command.hpp)
    check_options();
    const Config cfg = load_common(common);
    const int threads = static_cast<int>(cfg.run.threads);
    const Loading loading = to_enum<Loading>(path);  // one of the names, by the option's check
    const std::vector<PathPoint> points =
        loading_points(loading, pressures, cycle, axial_strain, strain_steps);
    const fs::path dir(output);
    const fs::path table = dir / "path.csv";
    const int axis = axis_name[0] - 'x';
    std::vector<PathRow> rows;
    size_t first = 0;
    std::optional<Simulation> sim;
    Vec3 l0 = Vec3::Zero();  // the initial cell lengths, for the cumulative strains
    if (resume && fs::exists(table)) {
      rows = read_path_table(table);
      for (size_t k = 0; k < rows.size(); ++k) {
        if (k >= points.size() ||
            std::abs(rows[k].target_pressure - points[k].pressure) > 1e-6 * points[k].pressure ||
            std::abs(rows[k].target_axial_strain - points[k].axial_strain) > 1e-9)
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
      apply_path_friction(*sim, cfg);
      l0 = cell_lengths(sim->cell());
    }
    // auto: more than one thread only where trial steps at the start find it faster
    if (threads == 0) sim->set_threads(measured_auto_threads(*sim));
    if (loading == Loading::Triaxial && !rectangular(sim->cell()))
      throw InputError(fmt::format(
          "{}: --path triaxial: expects a rectangular cell (its off-diagonal entries zero)", file));
    // The lengths the strains are counted from: the initial state's, or for a
    // triaxial test the consolidated state's (step 0), in each state's metadata.
    const auto path_meta = [&] {
      return StateMetadata{
          {"path.loading", to_string(loading)},
          {"path.axis", axis_name},
          {"path.initial_lengths", fmt::format("{:.17g} {:.17g} {:.17g}", l0[0], l0[1], l0[2])}};
    };
    fs::create_directories(dir);
    const DirectoryLock lock(dir);
    const double r_min = *std::min_element(sim->grains().radius.begin(), sim->grains().radius.end());
    Progress progress(common.json);
    const bool ok = follow_pressure_path(
        *sim, loading, axis, points, first, l0, [&](double p) { return step_settings(cfg, r_min, p); },
        [&](const Simulation& s, const PathResult& r) {
          const std::string name =
              loading == Loading::Triaxial
                  ? fmt::format("state_{:02d}_eps{:.4g}{}", r.point.index, r.point.axial_strain,
                                kStateExtension)
                  : fmt::format("state_{:02d}_{:.3g}Pa{}", r.point.index, r.point.pressure, kStateExtension);
          save_state(dir / name, s, path_meta());
          std::optional<Moduli> moduli;
          if (!no_moduli && r.outcome.equilibrium) moduli = compute_moduli(s, stiffness_options(cfg));
          rows.push_back(path_row(r, s, moduli, l0, axis, name));
          write_file_atomically(table, format_path_table(rows));
          progress.finish();
          if (!common.json) print_step(r, rows.back(), loading, moduli);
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

  static void print_step(const PathResult& r, const PathRow& row, Loading loading,
                         const std::optional<Moduli>& moduli) {
    std::string mod;
    if (moduli)
      mod = moduli->status == ModuliStatus::Ok
                ? fmt::format("  B {:.4g} G {:.4g} Pa  V_P {:.1f} V_S {:.1f} m/s", moduli->bulk,
                              moduli->shear, moduli->v_p, moduli->v_s)
                : fmt::format("  moduli: {}", moduli->message);
    if (loading == Loading::Triaxial) {
      fmt::print(
          "{:>2} eps_a {:.4f}  p {:>10.4g} Pa  q/p {:.4f}  angle {:.2f} deg  eps_v {:+.5f}  z* {:.4f}  "
          "sliding {:.3f}  equilibrium {}  {} steps  {:.1f} s{}\n",
          r.point.index, r.point.axial_strain, row.p, row.q_over_p, row.friction_angle, row.eps_v,
          r.stats.z_star, r.stats.sliding_fraction, r.outcome.equilibrium ? "yes" : "NO", r.outcome.steps,
          r.wall_seconds, mod);
      return;
    }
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
