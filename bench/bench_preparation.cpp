// Time to equilibrium of the preparation procedures (a timed run, not a test):
// for each procedure, from the same granular gas, the steps and the wall time
// to the equilibrium criterion of docs/physics.md, section 4, with Phi and z*.
//   build/bench/bench_preparation [grains] [seed] [procedures] [config.toml]
// (default 500 1 ABCD and the default configuration; a configuration file
// compares settings, e.g. cell.assembly_deviatoric_damping_ratio = 1.0 for the
// cell law before the shape changes had their own damping).
#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <string>

#include "analysis/packing_stats.hpp"
#include "config/config.hpp"
#include "protocols/preparation.hpp"
#include "session/setup.hpp"

using namespace packwave;

int main(int argc, char** argv) try {
  Config cfg = argc > 4 ? load_config(argv[4]) : Config{};
  cfg.preparation.grains = argc > 1 ? std::atol(argv[1]) : 500;
  cfg.preparation.seed = argc > 2 ? std::atol(argv[2]) : 1;
  const std::string which = argc > 3 ? argv[3] : "ABCD";
  fmt::print("{:>4} {:>7} {:>10} {:>10} {:>12} {:>8} {:>8} {:>6}\n", "proc", "grains", "steps", "wall_s",
             "steps/s", "Phi", "z*", "equil");
  for (char c : which) {
    const Protocol protocol = to_enum<Protocol>(std::string(1, c));
    const PreparationPlan plan = preparation_plan(cfg, protocol);
    Simulation sim = make_gas_simulation(cfg, assembly_friction(plan));
    const auto t0 = std::chrono::steady_clock::now();
    const PreparationOutcome out = prepare_packing(sim, plan);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const PackingStats s = packing_stats(sim);
    fmt::print("{:>4} {:>7} {:>10} {:>10.1f} {:>12.4g} {:>8.4f} {:>8.3f} {:>6}\n", c, s.grains, out.steps,
               wall, out.steps / wall, s.phi, s.z_star, out.equilibrium ? "yes" : "NO");
    std::fflush(stdout);
  }
  return 0;
} catch (const std::exception& e) {
  fmt::print(stderr, "bench_preparation: {}\n", e.what());
  return 2;
}
