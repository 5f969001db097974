// Timed throughput run: particle-steps per second per core of full time steps
// (Verlet list rebuilds included) on dense frictional packings, for several
// sizes and thread counts, and the memory per grain. Median of `repeats` runs.
//   build/bench/bench_throughput [--liquid W] [--walls] [--threads T] [grains...]
// (default 4000 100000 1000000 grains, 1 then 2 threads; --threads T: T alone,
// for a profile of one thread count).
// --liquid W wets the packing with liquid content W (docs/physics.md, section
// 15: the paper's 0.5 % is 0.005) before the timed runs, and reports its bridges
// per grain: the cost of the bridges beside the dry packing's.
// --walls puts a laboratory's three walls around the packing (a floor, a top
// plane and a vertical cylinder, dynamics/walls.hpp) a diameter clear of every
// grain: each grain's test against each wall, what a walled sample pays for
// its grains away from the walls, beside the periodic packing's pass.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "dense_packing.hpp"

using namespace packwave;

namespace {

double resident_mib() {
  std::ifstream f("/proc/self/status");
  std::string key;
  while (f >> key) {
    if (key == "VmRSS:") {
      double kib = 0;
      f >> kib;
      return kib / 1024.0;
    }
    std::getline(f, key);
  }
  return 0.0;
}

/// A floor, a top plane and a vertical cylinder around the cell's box, a
/// diameter clear of every grain (x = H s, s in [0, 1)^3).
WallSet clear_walls(const Simulation& sim) {
  const Mat3& h = sim.cell().matrix();
  const double d = 2.0 * *std::max_element(sim.grains().radius.begin(), sim.grains().radius.end());
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (int c = 0; c < 8; ++c) {
    const Vec3 corner = h * Vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1);
    lo = lo.cwiseMin(corner);
    hi = hi.cwiseMax(corner);
  }
  WallSet set;
  Wall floor;
  floor.name = "floor";
  floor.facing = 1.0;
  floor.position = floor.base = lo.z() - d;
  Wall top = floor;
  top.name = "piston";
  top.facing = -1.0;
  top.position = top.base = hi.z() + d;
  Wall side;
  side.name = "side";
  side.shape = WallShape::Cylinder;
  side.center_x = 0.5 * (lo.x() + hi.x());
  side.center_y = 0.5 * (lo.y() + hi.y());
  side.radius = 0.5 * std::hypot(hi.x() - lo.x(), hi.y() - lo.y()) + d;
  set.walls = {floor, top, side};
  return set;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<long> sizes;
  double liquid = 0.0;
  bool walls = false;
  std::vector<int> thread_counts = {1, 2};
  for (int k = 1; k < argc; ++k) {
    if (std::string(argv[k]) == "--threads" && k + 1 < argc) {
      thread_counts = {std::max(1, std::atoi(argv[++k]))};
      continue;
    }
    if (std::string(argv[k]) == "--walls") {
      walls = true;
      continue;
    }
    if (std::string(argv[k]) == "--liquid" && k + 1 < argc) {
      liquid = std::atof(argv[++k]);
      continue;
    }
    sizes.push_back(std::atol(argv[k]));
  }
  if (sizes.empty()) sizes = {4000, 100000, 1000000};
  const int repeats = 3;
  fmt::print("{:>9} {:>7} {:>7} {:>12} {:>16} {:>12} {:>9} {:>12} {:>14}\n", "grains", "threads", "steps",
             "wall_s", "p-steps/s/core", "pairs/grain", "z", "bytes/grain", "steps/rebuild");
  if (liquid > 0.0)
    fmt::print("wet: liquid content {:g}, bridges per grain at the end of each line's runs\n", liquid);
  for (long n : sizes) {
    for (int threads : thread_counts) {
      const double before = resident_mib();
      Simulation sim = bench::dense_packing(static_cast<Index>(n), threads);
      if (walls) sim.set_walls(clear_walls(sim));
      if (liquid > 0.0) {
        CapillaryParams c;
        c.liquid_content = liquid;
        c.bridge.surface_tension = 0.032;
        sim.set_capillary(c);
        sim.run(200);  // the bridges formed, the forces with them
      }
      const double bytes_per_grain = (resident_mib() - before) * 1024.0 * 1024.0 / double(n);
      const long steps = std::max(20L, 40000000L / n);
      std::vector<double> rates;
      double wall = 0.0;
      const long builds0 = sim.neighbors().builds();
      for (int r = 0; r < repeats; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        sim.run(steps);
        wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        rates.push_back(double(steps) * double(n) / wall / threads);
      }
      std::sort(rates.begin(), rates.end());
      const double per_build =
          double(repeats * steps) / double(std::max(1L, sim.neighbors().builds() - builds0));
      // z: touching contacts per grain at the end (what the pass's cost depends on).
      const auto& touching = sim.contacts().touching;
      const double z = 2.0 * double(std::count(touching.begin(), touching.end(), 1)) / double(n);
      fmt::print("{:>9} {:>7} {:>7} {:>12.3f} {:>16.4g} {:>12.2f} {:>9.2f} {:>12.0f} {:>14.0f}\n", n, threads,
                 steps, wall, rates[repeats / 2], double(sim.neighbors().pairs().size()) / double(n), z,
                 bytes_per_grain, per_build);
      if (liquid > 0.0)
        fmt::print("{:>9} bridges/grain {:.2f} ({:.2f} apart)\n", "",
                   2.0 * double(sim.bridges().bridges) / double(n),
                   2.0 * double(sim.bridges().separated) / double(n));
    }
  }
  return 0;
}
