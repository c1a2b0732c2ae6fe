// Kernels of the local stability analysis (PHYSICS.md §6), seed bed. A map point is the
// uniform state (phi0 root solve, drag Jets), classification (closed-form Wallis test and
// the double-root cubic) and the Briggs–Bers continuation of k+ at the forcing frequency.
#include <benchmark/benchmark.h>

#include <numbers>

#include "voidwave/common/scene.hpp"
#include "voidwave/stability/map.hpp"

namespace {
using namespace voidwave;

const stability::LocalInputs& seed_inputs() {
  static const stability::LocalInputs in =
      stability::local_inputs_from_scene(Scene::builtin_seed());
  return in;
}

// The seed bed's dispersion relation, built outside the timed loops.
stability::LocalDispersion seed_dispersion() {
  const stability::LocalInputs& in = seed_inputs();
  return stability::LocalDispersion(
      stability::uniform_bed(in.suspension, in.closures, in.superficial_velocity));
}

void BM_UniformBed(benchmark::State& st) {
  const stability::LocalInputs& in = seed_inputs();
  for (auto _ : st)
    benchmark::DoNotOptimize(
        stability::uniform_bed(in.suspension, in.closures, in.superficial_velocity));
}
BENCHMARK(BM_UniformBed);

void BM_Classify(benchmark::State& st) {
  const stability::LocalDispersion d = seed_dispersion();
  for (auto _ : st) benchmark::DoNotOptimize(d.classify());
}
BENCHMARK(BM_Classify);

void BM_DownstreamWavenumber(benchmark::State& st) {
  const stability::LocalDispersion d = seed_dispersion();
  for (auto _ : st) benchmark::DoNotOptimize(d.downstream_wavenumber(2.0 * std::numbers::pi * 2.0));
}
BENCHMARK(BM_DownstreamWavenumber);

void BM_MaxTemporalGrowth(benchmark::State& st) {
  const stability::LocalDispersion d = seed_dispersion();
  for (auto _ : st) benchmark::DoNotOptimize(d.max_temporal_growth());
}
BENCHMARK(BM_MaxTemporalGrowth);

void BM_MapPoint(benchmark::State& st) {
  const stability::MapAxis x{"fluid.superficial_velocity", 0.012, 0.12, 64};
  const stability::MapAxis y{"base.frequency", 0.2, 6.0, 64};
  int n = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(
        stability::evaluate_map_point(seed_inputs(), x, n % 64, y, (n / 64) % 64));
    ++n;
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_MapPoint);

}  // namespace

BENCHMARK_MAIN();
