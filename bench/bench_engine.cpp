// Google Benchmark of the engine kernels on dense frictional packings
// (bench/dense_packing.hpp): the force pass, the neighbour-list rebuild and a
// full time step. items_per_second is particle-steps per second (all threads).
//   build/bench/bench_engine --benchmark_filter=ForcePass
#include <benchmark/benchmark.h>

#include "dense_packing.hpp"

using namespace packwave;

namespace {

void BM_ForcePass(benchmark::State& state) {
  Simulation sim = bench::dense_packing(static_cast<Index>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) {
    sim.compute_forces();
    benchmark::DoNotOptimize(sim.stress().data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["pairs_per_grain"] = double(sim.neighbors().pairs().size()) / double(state.range(0));
}

void BM_NeighborRebuild(benchmark::State& state) {
  Simulation sim = bench::dense_packing(static_cast<Index>(state.range(0)), static_cast<int>(state.range(1)));
  NeighborList list;
  list.set_threads(static_cast<int>(state.range(1)));
  std::vector<Vec3> s = sim.grains().reduced;
  for (auto _ : state) {
    list.build(sim.cell(), s, sim.grains().radius, sim.integration().skin);
    benchmark::DoNotOptimize(list.pairs().data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_TimeStep(benchmark::State& state) {
  Simulation sim = bench::dense_packing(static_cast<Index>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) sim.run(1);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void sizes(benchmark::internal::Benchmark* b) {
  for (long n : {4000L, 100000L})
    for (long t : {1L, 2L}) b->Args({n, t});
  b->ArgNames({"grains", "threads"})->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace

BENCHMARK(BM_ForcePass)->Apply(sizes);
BENCHMARK(BM_NeighborRebuild)->Apply(sizes);
BENCHMARK(BM_TimeStep)->Apply(sizes);
BENCHMARK_MAIN();
