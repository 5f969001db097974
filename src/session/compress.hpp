// The use case "follow a loading path" (`packwave compress`,
// `packwave.compress`): isotropic, oedometric or triaxial
// (protocols/pressure_path.hpp), each step to equilibrium, its moduli, one row
// of the path table (io/path_table.hpp, made by report/) and, with an output
// directory, one state per step and path.csv, resumed after the last completed
// step.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "config/config.hpp"
#include "elasticity/stiffness.hpp"
#include "io/path_table.hpp"
#include "protocols/pressure_path.hpp"
#include "session/arguments.hpp"

namespace packwave::session {

struct CompressRequest {
  Loading loading = Loading::Isotropic;
  std::optional<int> axis;             ///< 0, 1, 2 (x, y, z); oedometric and triaxial; default z
  std::vector<double> pressures;       ///< [Pa]; empty: the paper's half-decades
  bool cycle = false;                  ///< back down the same pressures
  std::optional<double> axial_strain;  ///< triaxial: the final axial strain, compression positive
  std::optional<int> strain_steps;     ///< triaxial: equal strain steps (default 20)
  bool moduli = true;                  ///< the moduli of each state
  /// path.csv and one state per step; empty: nothing written.
  std::filesystem::path output;
  bool resume = false;  ///< continue after the last completed step of output/path.csv
  std::string state;    ///< the starting state's file, for messages; may be empty
};

/// The rules of a request that no single option's range says (a triaxial path
/// takes one pressure and an axial strain in (0, 0.5], no cycle; the axis only
/// where the path has one): InputError naming the arguments in `style`.
void check_compress_request(const CompressRequest& request, ArgumentStyle style);

/// One step done (its row already in the table, and the table on disk).
struct CompressStep {
  const PathResult& result;
  const PathRow& row;
  const std::optional<Moduli>& moduli;
  size_t points = 0;  ///< of the whole path
};

struct CompressObserver {
  /// After each equilibrium check of a step; false stops.
  std::function<bool(const Simulation&, const EquilibriumResiduals&)> checked;
  /// After each step; false stops.
  std::function<bool(const CompressStep&)> step;
};

struct CompressResult {
  std::vector<PathRow> rows;    ///< every step of the path so far (a resumed one's included)
  bool completed = false;       ///< false: a step without equilibrium, or stopped
  std::filesystem::path table;  ///< output/path.csv, when written
  /// The packing was renumbered along a Morton curve before the path
  /// (dynamics/grain_order.hpp): its states number the grains in that order.
  bool renumbered = false;
  /// Why the path stopped at a step that left the model's domain (config/domain.hpp:
  /// its mean overlap beyond validation.max_mean_overlap), that step neither
  /// saved nor in the table; empty otherwise.
  std::string left_domain;
};

/// Follow the path from `sim`, advanced in place (resumed: `sim` becomes the
/// state of the last completed step). InputError (nothing written) for a bad
/// request or a table that does not follow it.
[[nodiscard]] CompressResult compress(Simulation& sim, const Config& config, const CompressRequest& request,
                                      const CompressObserver& observer = {},
                                      ArgumentStyle style = ArgumentStyle::Python);

}  // namespace packwave::session
