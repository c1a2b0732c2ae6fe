// Whole-run DEM throughput driver, the voidwave half of bench/dem/run_dem_vs_lammps.sh.
// Same workload as ../shared/anchors/lammps/ (README there): 2500 spheres d = 1 mm,
// ρ = 2500 kg/m³ in a 0.02 m wide box, k_n = 1000 N/m, e = 0.9, μ = 0.3,
// k_t = 2/7 k_n, η_t = η_n/2, dt = 5e-6 s, skin 0.1 mm.
//
//   dem_vs_lammps settle LATTICE_DATA CHECKPOINT     settle as in.settle, write checkpoint
//   dem_vs_lammps time CHECKPOINT STEPS THREADS      1000 warm-up steps, then time STEPS
//   dem_vs_lammps vibrated CHECKPOINT STEPS THREADS A F WARMUP
//                 the base oscillating as z_b = A sin(2πf t) from now (bench/dem/in.vibrated),
//                 WARMUP steps of it, then time STEPS (neighbour rebuilds inside them)
//
// `time` prints one line "voidwave threads=T steps=S atoms=N loop=... s  X particle-steps/s".
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "voidwave/dem/initial_conditions.hpp"
#include "voidwave/dem/system.hpp"

namespace vd = voidwave::dem;

namespace {

vd::DemParameters anchor_parameters() {
  vd::DemParameters p;
  p.particles = {1.0e-3, 2500.0};
  p.contact.normal_stiffness = 1000.0;
  p.contact.restitution = 0.9;
  p.contact.friction_coefficient = 0.3;
  p.container = {0.02, 0.25};
  p.integration.time_step = 5.0e-6;
  p.integration.neighbour_skin = 1.0e-4;
  return p;
}

void print_bed(const char* label, const vd::DemSystem& s) {
  const auto c = s.contact_statistics();
  const double phi = static_cast<double>(s.size()) * vd::kPi * 0.25e-6 / (0.02 * c.bed_top);
  std::printf(
      "%s: Z_pp=%.4f Z_incl_walls=%.4f bed_top=%.5f m phi=%.4f max_overlap=%.3e m "
      "wall_contacts=%lld/%lld/%lld\n",
      label, c.coordination, c.coordination_with_walls, c.bed_top, phi, c.max_overlap,
      static_cast<long long>(c.left_wall_contacts), static_cast<long long>(c.right_wall_contacts),
      static_cast<long long>(c.base_contacts));
}

int usage() {
  std::fprintf(
      stderr,
      "usage: dem_vs_lammps settle LATTICE_DATA CHECKPOINT\n"
      "       dem_vs_lammps time CHECKPOINT STEPS THREADS\n"
      "       dem_vs_lammps vibrated CHECKPOINT STEPS THREADS AMPLITUDE FREQUENCY WARMUP\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc < 2) return usage();
  const std::string mode = argv[1];
  if (mode == "settle" && argc == 4) {
    const auto p = anchor_parameters();
    vd::DemSystem s(p, vd::read_lammps_data(argv[2], p.particles), {1, 100});
    std::fputs(vd::describe(s.constants()).c_str(), stdout);
    const auto report = vd::settle(s);
    std::printf("SETTLED=%d at step %lld time %.4f s KE=%.3e J rebuilds=%lld\n",
                report.settled ? 1 : 0, static_cast<long long>(s.step()), s.time(),
                report.kinetic_energy, static_cast<long long>(s.neighbour_rebuilds()));
    print_bed("BED", s);
    s.save_checkpoint(argv[3]);
    return report.settled ? 0 : 1;
  }
  const bool vibrated = mode == "vibrated" && argc == 8;
  if ((mode == "time" && argc == 5) || vibrated) {
    const long long steps = std::atoll(argv[3]);
    const int threads = std::atoi(argv[4]);
    auto s = vd::DemSystem::load_checkpoint(argv[2], {threads, 1000});
    if (vibrated) s.start_piston({std::atof(argv[5]), std::atof(argv[6])});
    s.run(vibrated ? std::atoll(argv[7]) : 1000);
    const long long rebuilds0 = s.neighbour_rebuilds();
    const auto t0 = std::chrono::steady_clock::now();
    s.run(steps);
    const auto t1 = std::chrono::steady_clock::now();
    const double loop = std::chrono::duration<double>(t1 - t0).count();
    std::printf(
        "voidwave threads=%d steps=%lld atoms=%zu loop=%.4f s  %.4e particle-steps/s"
        "  rebuilds=%lld\n",
        s.threads(), steps, s.size(), loop,
        static_cast<double>(s.size()) * static_cast<double>(steps) / loop,
        static_cast<long long>(s.neighbour_rebuilds() - rebuilds0));
    print_bed("AFTER", s);
    return 0;
  }
  return usage();
} catch (const std::exception& e) {
  std::fprintf(stderr, "dem_vs_lammps: %s\n", e.what());
  return 1;
}
