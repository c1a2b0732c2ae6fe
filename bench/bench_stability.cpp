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

// One query of the seed bed's dispersion relation per iteration: Q(d).
template <class Query>
void BM_Dispersion(benchmark::State& st, Query q) {
  const stability::LocalDispersion d = seed_dispersion();
  for (auto _ : st) benchmark::DoNotOptimize(q(d));
}
BENCHMARK_CAPTURE(BM_Dispersion, Classify,
                  [](const stability::LocalDispersion& d) { return d.classify(); });
BENCHMARK_CAPTURE(BM_Dispersion, DownstreamWavenumber, [](const stability::LocalDispersion& d) {
  return d.downstream_wavenumber(2.0 * std::numbers::pi * 2.0);
});
BENCHMARK_CAPTURE(BM_Dispersion, MaxTemporalGrowth,
                  [](const stability::LocalDispersion& d) { return d.max_temporal_growth(); });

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
