#include "session/compress.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "analysis/packing_stats.hpp"
#include "config/domain.hpp"
#include "dynamics/contact_view.hpp"
#include "dynamics/grain_order.hpp"
#include "io/atomic_file.hpp"
#include "io/directory_lock.hpp"
#include "io/state_file.hpp"
#include "report/reports.hpp"
#include "session/resources.hpp"
#include "session/setup.hpp"

namespace packwave::session {

namespace {

namespace fs = std::filesystem;

/// The rows of a table to resume and the state of its last one; InputError
/// when the table does not follow `points` or a step did not reach equilibrium.
std::vector<PathRow> resumable_rows(const fs::path& table, const std::vector<PathPoint>& points,
                                    const std::string& output) {
  std::vector<PathRow> rows = read_path_table(table);
  for (size_t k = 0; k < rows.size(); ++k) {
    if (k >= points.size() ||
        std::abs(rows[k].target_pressure - points[k].pressure) > 1e-6 * points[k].pressure ||
        std::abs(rows[k].target_axial_strain - points[k].axial_strain) > 1e-9)
      throw InputError(
          fmt::format("{}: data row {}: the table does not follow the requested pressures; use another {}",
                      table.string(), k + 1, output));
    if (!rows[k].equilibrium)
      throw InputError(fmt::format("{}: data row {}: this step did not reach equilibrium; nothing to resume",
                                   table.string(), k + 1));
  }
  return rows;
}

/// The cell lengths a resumed path counts its strains from, kept in the
/// metadata of each of its states.
Vec3 initial_lengths(const StateMetadata& meta, const fs::path& state, const std::string& output) {
  const auto it = meta.find("path.initial_lengths");
  if (it == meta.end())
    throw InputError(fmt::format("{}: no path.initial_lengths in the state's metadata; use another {}",
                                 state.string(), output));
  Vec3 l0;
  std::istringstream in(it->second);
  in >> l0[0] >> l0[1] >> l0[2];
  return l0;
}

std::string state_name(Loading loading, const PathPoint& point) {
  return loading == Loading::Triaxial
             ? fmt::format("state_{:02d}_eps{:.4g}{}", point.index, point.axial_strain, kStateExtension)
             : fmt::format("state_{:02d}_{:.3g}Pa{}", point.index, point.pressure, kStateExtension);
}

}  // namespace

void check_compress_request(const CompressRequest& req, ArgumentStyle style) {
  const auto name = [style](std::string_view n) { return argument_name(n, style); };
  if (req.loading == Loading::Triaxial) {
    if (req.pressures.size() != 1)
      throw InputError(fmt::format("{} triaxial: expects one {} value, the lateral pressure P [Pa], e.g. {}",
                                   name("path"), name("pressures"),
                                   style == ArgumentStyle::Cli ? "--pressures 1e5" : "pressures=[1e5]"));
    if (!req.axial_strain)
      throw InputError(fmt::format("{} triaxial: expects {} E, the final axial strain (0 < E <= 0.5)",
                                   name("path"), name("axial_strain")));
    if (!(*req.axial_strain > 0.0 && *req.axial_strain <= 0.5))
      throw InputError(
          fmt::format("{}: expects a number in (0, 0.5], got {}", name("axial_strain"), *req.axial_strain));
    if (req.cycle)
      throw InputError(
          fmt::format("{}: not a triaxial option (the path goes one way, in axial strain)", name("cycle")));
  } else {
    if (req.axial_strain)
      throw InputError(fmt::format("{}: only with {} triaxial", name("axial_strain"), name("path")));
    if (req.strain_steps)
      throw InputError(fmt::format("{}: only with {} triaxial", name("strain_steps"), name("path")));
  }
  if (req.loading == Loading::Isotropic && req.axis)
    throw InputError(fmt::format("{}: only with {} oedometric or triaxial", name("axis"), name("path")));
  for (double p : req.pressures)
    if (!(std::isfinite(p) && p > 0.0))
      throw InputError(fmt::format("{}: expects a number > 0 [Pa], got {}", name("pressures"), p));
}

CompressResult compress(Simulation& sim, const Config& cfg, const CompressRequest& req,
                        const CompressObserver& observer, ArgumentStyle style) {
  check_compress_request(req, style);
  // Each pressure within the model's domain for the state's grains (config/domain.hpp).
  for (double p : req.pressures)
    if (const std::string e = stress_domain_error(sim.material(), cfg.validation.max_mean_overlap, p,
                                                  argument_name("pressures", style));
        !e.empty())
      throw InputError(e);
  keep_freed_memory();  // a stiffness solve per point
  const int axis = req.axis.value_or(2);
  const std::vector<PathPoint> points = loading_points(
      req.loading, req.pressures, req.cycle, req.axial_strain.value_or(0.0), req.strain_steps.value_or(20));
  const bool writes = !req.output.empty();
  CompressResult result;
  if (writes) result.table = req.output / "path.csv";
  // Checked before anything changes `sim` (a refused request leaves it as it was).
  if (req.loading == Loading::Triaxial && !rectangular(sim.cell()))
    throw InputError(fmt::format("{}{} triaxial: expects a rectangular cell (its off-diagonal entries zero)",
                                 req.state.empty() ? "" : req.state + ": ", argument_name("path", style)));
  size_t first = 0;
  Vec3 l0 = Vec3::Zero();  // the initial cell lengths, for the cumulative strains
  bool resumed = false;
  if (writes && req.resume && fs::exists(result.table)) {
    result.rows = resumable_rows(result.table, points, argument_name("output", style));
    if (!result.rows.empty()) {
      first = result.rows.size();
      StateMetadata meta;
      const fs::path last = req.output / result.rows.back().state;
      sim = load_state(last, static_cast<int>(cfg.run.threads), cfg.validation, &meta);
      l0 = initial_lengths(meta, last, argument_name("output", style));
      resumed = true;
    }
  }
  // A packing in another program's order is threaded badly (dynamics/grain_order.hpp);
  // a resumed path's states are in the order its start gave them.
  result.renumbered = !resumed && renumber_if_scattered(sim);
  if (!resumed) {
    apply_path_friction(sim, cfg);
    l0 = cell_lengths(sim.cell());
  }
  // auto: more than one thread only where trial steps at the start find it faster
  choose_threads(sim, cfg.run.threads, ThreadTrial::Packing);
  // The lengths the strains are counted from: the initial state's, or for a
  // triaxial test the consolidated state's (step 0), in each state's metadata.
  const std::string axis_name(1, char('x' + axis));
  const auto path_meta = [&] {
    return StateMetadata{
        {"path.loading", to_string(req.loading)},
        {"path.axis", axis_name},
        {"path.initial_lengths", fmt::format("{:.17g} {:.17g} {:.17g}", l0[0], l0[1], l0[2])}};
  };
  std::optional<DirectoryLock> lock;
  if (writes) {
    fs::create_directories(req.output);
    lock.emplace(req.output);
  }
  const double r_min = *std::min_element(sim.grains().radius.begin(), sim.grains().radius.end());
  result.completed = follow_pressure_path(
      sim, req.loading, axis, points, first, l0, [&](double p) { return step_settings(cfg, r_min, p); },
      [&](const Simulation& s, const PathResult& r) {
        // A state beyond the small overlaps Hertz's law vouches for is not kept.
        if (const double h = mean_overlap_over_diameter(s); h > cfg.validation.max_mean_overlap) {
          result.left_domain = fmt::format(
              "the path stopped at step {} ({:.4g} Pa), which left the model's domain: mean overlap {:.3g} "
              "diameters, beyond "
              "validation.max_mean_overlap {:g} (config/domain.hpp); the step is neither saved nor in the "
              "table",
              r.point.index, r.point.pressure, h, cfg.validation.max_mean_overlap);
          return false;
        }
        const std::string name = writes ? state_name(req.loading, r.point) : std::string();
        if (writes) save_state(req.output / name, s, path_meta());
        std::optional<Moduli> moduli;
        if (req.moduli && r.outcome.equilibrium) moduli = compute_moduli(s, stiffness_options(cfg));
        result.rows.push_back(path_row(r, s, moduli, l0, axis, name));
        if (writes) write_file_atomically(result.table, format_path_table(result.rows));
        return !observer.step || observer.step({r, result.rows.back(), moduli, points.size()});
      },
      [&](const Simulation& s, const EquilibriumResiduals& r) {
        return !observer.checked || observer.checked(s, r);
      });
  if (!result.left_domain.empty()) result.completed = false;
  return result;
}

}  // namespace packwave::session
