// Timed stiffness solve: assembly, CHOLMOD factorisation and condensation of
// the moduli (elasticity/stiffness.hpp), for packings of growing size.
//   build/bench/bench_moduli [--threads T] [grains...]   (default 1000 4000 16000 32000 64000 100000)
//   build/bench/bench_moduli --threads T FILE.pwstate ... (real equilibrium states)
// Synthetic packings are the dense frictional ones of dense_packing.hpp (not
// in equilibrium, so the geometric term is left out: it would make their
// matrix indefinite); the cost depends on the contact graph, which is that of
// a dense packing. Median of 3 runs.
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "dense_packing.hpp"
#include "elasticity/stiffness.hpp"
#include "session/setup.hpp"

using namespace packwave;

namespace {

void report(const std::string& name, const Simulation& sim, StiffnessOptions opt) {
  std::vector<Moduli> runs;
  for (int r = 0; r < 3; ++r) runs.push_back(compute_moduli(sim, opt));
  std::sort(runs.begin(), runs.end(),
            [](const Moduli& a, const Moduli& b) { return a.solve_seconds < b.solve_seconds; });
  const Moduli& m = runs[1];
  fmt::print("{:>24} {:>8} {:>9} {:>9} {:>10.3f} {:>10.3f} {:>10.3f}  {}\n", name, sim.grains().size(),
             m.contacts, m.unknowns, m.assembly_seconds, m.factor_seconds, m.solve_seconds,
             to_string(m.status));
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 1;
  std::vector<std::string> args;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--threads" && k + 1 < argc)
      threads = std::atoi(argv[++k]);
    else
      args.push_back(a);
  }
  fmt::print("stiffness solve, {} thread(s), median of 3\n", threads);
  fmt::print("{:>24} {:>8} {:>9} {:>9} {:>10} {:>10} {:>10}\n", "packing", "grains", "contacts", "unknowns",
             "assembly_s", "factor_s", "total_s");
  StiffnessOptions opt;
  opt.threads = threads;
  if (args.empty()) args = {"1000", "4000", "16000", "32000", "64000", "100000"};
  for (const std::string& a : args) {
    if (a.find(".pwstate") != std::string::npos) {
      const Config cfg;
      report(a.substr(a.size() > 24 ? a.size() - 24 : 0), read_packing(a, cfg, threads), opt);
    } else {
      StiffnessOptions synthetic = opt;
      synthetic.geometric = false;
      report("dense synthetic", bench::dense_packing(std::atol(a.c_str()), threads), synthetic);
    }
  }
  return 0;
}
