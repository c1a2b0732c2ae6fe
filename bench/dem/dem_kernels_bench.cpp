// Google Benchmark of the DEM step on a packed bed, one case per compiled variant of the
// hot loop (STYLE.md habit 2: a disabled feature costs nothing, and this shows it).
// Bed: 2000 spheres d = 1 mm on a triangular lattice in a 2 cm column, compressed by
// gravity for 2000 steps before timing; anchor contact law (k_n = 1000 N/m, e = 0.9,
// dt = 5e-6 s). items_per_second = particle-steps per second.
#include <benchmark/benchmark.h>

#include <cmath>

#include "voidwave/dem/system.hpp"

namespace vd = voidwave::dem;

namespace {

vd::DemSystem packed_bed(double friction, double cohesion, double amplitude, int threads) {
  vd::DemParameters p;
  p.contact.normal_stiffness = 1000.0;
  p.contact.restitution = 0.9;
  p.contact.friction_coefficient = friction;
  p.contact.cohesion = cohesion;
  p.container = {0.02, 0.25};
  p.piston = {amplitude, amplitude > 0.0 ? 2.0 : 0.0};
  p.integration.time_step = 5.0e-6;
  p.integration.initial_overlap_tolerance = 1.0e-9;  // touching lattice: round-off overlaps
  const double d = 1.0e-3, dz = d * std::sqrt(3.0) / 2.0;
  vd::ParticleSet s;
  for (int row = 0; static_cast<int>(s.size()) < 2000; ++row) {
    const bool odd = row % 2 == 1;
    for (int i = 0; i < (odd ? 19 : 20) && static_cast<int>(s.size()) < 2000; ++i) {
      s.add((odd ? d : 0.5 * d) + i * d, 0.5 * d + row * dz + 1.0e-9);
    }
  }
  vd::DemSystem sys(p, s, {threads, 1000});
  sys.run(2000);
  return sys;
}

void step(benchmark::State& state, double friction, double cohesion, double amplitude) {
  auto sys = packed_bed(friction, cohesion, amplitude, static_cast<int>(state.range(0)));
  for (auto _ : state) sys.run(100);  // NOLINT(clang-analyzer-deadcode.DeadStores)
  state.SetItemsProcessed(state.iterations() * 100 * static_cast<std::int64_t>(sys.size()));
  state.counters["coordination"] = sys.contact_statistics().coordination;
}

void BM_Frictionless(benchmark::State& s) { step(s, 0.0, 0.0, 0.0); }
void BM_Friction(benchmark::State& s) { step(s, 0.3, 0.0, 0.0); }
void BM_FrictionCohesion(benchmark::State& s) { step(s, 0.3, 1.0e-6, 0.0); }
void BM_FrictionMovingPiston(benchmark::State& s) { step(s, 0.3, 0.0, 1.0e-4); }

}  // namespace

BENCHMARK(BM_Frictionless)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Friction)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FrictionCohesion)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FrictionMovingPiston)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
