// What crosses between the threads (issue 36, item 2): for a packing and its
// replicas, the thread ranges the force pass would give T threads
// (dynamics/force_partition.cpp), with the pairs two ranges share (each
// evaluated twice), the grains with a ghost (copied each step for the other
// ranges) and the largest range's cost over the mean. No timing: the boundary
// of the partition, measured for thread counts this machine cannot run.
//   build/bench/bench_partition STATE [K ...]
// (K: replicas K x K x K of the state, default 1 2 3; T = 2, 4, 8, 16, 32, 64).
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "dynamics/force_pass.hpp"
#include "dynamics/replicate.hpp"
#include "io/state_file.hpp"

using namespace packwave;

int main(int argc, char** argv) {
  if (argc < 2) {
    fmt::print(stderr, "usage: bench_partition STATE [K ...]\n");
    return 2;
  }
  std::vector<int> replicas;
  for (int k = 2; k < argc; ++k) replicas.push_back(std::max(1, std::atoi(argv[k])));
  if (replicas.empty()) replicas = {1, 2, 3};
  const Simulation state = load_state(argv[1]);
  fmt::print("{:>9} {:>7} {:>10} {:>11} {:>9} {:>11} {:>9} {:>10}\n", "grains", "threads", "pairs", "cross",
             "cross %", "ghosts", "ghost %", "max/mean");
  for (const int k : replicas) {
    const Simulation sim = k == 1 ? state : replicate(state, {k, k, k});
    const auto pairs = sim.neighbors().pairs();
    const Index n = sim.grains().size();
    for (const int t : {2, 4, 8, 16, 32, 64}) {
      if (Index(t) * ForcePass::kGrainBlock > n) break;  // fewer blocks than threads
      ForcePass pass;
      pass.partition(pairs, n, t, sim.contacts().touching);
      const auto costs = pass.range_costs();
      double mean = 0.0;
      double largest = 0.0;
      for (const auto c : costs) {
        mean += double(c) / double(t);
        largest = std::max(largest, double(c));
      }
      fmt::print("{:>9} {:>7} {:>10} {:>11} {:>9.2f} {:>11} {:>9.2f} {:>10.3f}\n", n, t, pairs.size(),
                 pass.cross_pair_count(), 100.0 * double(pass.cross_pair_count()) / double(pairs.size()),
                 pass.ghost_count(), 100.0 * double(pass.ghost_count()) / double(n), largest / mean);
    }
  }
  return 0;
}
