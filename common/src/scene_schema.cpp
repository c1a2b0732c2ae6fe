// Every scene key voidwave knows: type, SI unit, default and why, allowed range.
// A model parameter that PHYSICS.md does not fix is a key here with its default justified.
#include <limits>

#include "voidwave/common/scene.hpp"

namespace voidwave {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr ValueRange positive{0.0, kInf, true, false};
constexpr ValueRange non_negative{0.0, kInf, false, false};
}  // namespace

std::vector<KeySpec> base_scene_keys();
std::vector<SectionSpec> dem_scene_sections();

const std::vector<SectionSpec>& scene_sections() {
  static const std::vector<SectionSpec> sections = [] {
    std::vector<SectionSpec> s = {
        {"particles", true, "the beads (PHYSICS.md §1)"},
        {"fluid", false, "the liquid and the flow; absent: dry granular scene"},
        {"base", false, "the vibrating porous piston z_b = A sin(2 pi f t); absent: fixed base"},
        {"channel", true, "the vertical channel"},
        {"twofluid", true, "the 1D two-fluid model run (PHYSICS.md §5)"},
        {"closures", true, "continuum closures shared by twofluid, linear-stability, fitting"},
        {"closures.particle_pressure", true, "particle pressure P_p(phi) (PHYSICS.md §5)"},
        {"closures.particle_viscosity", true, "particle viscosity mu_p(phi) (PHYSICS.md §5)"},
    };
    for (SectionSpec& d : dem_scene_sections()) s.push_back(d);
    return s;
  }();
  return sections;
}

// Keys of the DEM sections ([dem], ...): common/src/scene_schema_dem.cpp.
std::vector<KeySpec> dem_scene_keys();
std::vector<SectionSpec> dem_scene_sections();

const std::vector<KeySpec>& scene_keys() {
  static const std::vector<KeySpec> keys = [] {
    std::vector<KeySpec> k = base_scene_keys();
    for (KeySpec& d : dem_scene_keys()) k.push_back(std::move(d));
    return k;
  }();
  return keys;
}

std::vector<KeySpec> base_scene_keys() {
  return {
      {"particles.diameter",
       ValueKind::number,
       "m",
       "bead diameter d; seed: 1.0 mm",
       "1.0e-3",
       false,
       {0.0, 0.1, true, false}},
      {"particles.density",
       ValueKind::number,
       "kg/m^3",
       "bead density rho_p; seed: glass, 2500",
       "2500.0",
       false,
       {0.0, 1e5, true, false}},

      {"particles.count",
       ValueKind::integer,
       "",
       "number of beads; seed: 2500",
       "2500",
       false,
       {1.0, 1e9, false, false}},
      {"fluid.density",
       ValueKind::number,
       "kg/m^3",
       "liquid density rho_f; seed: water, 1000",
       "1000.0",
       false,
       {0.0, 1e5, true, false}},
      {"fluid.viscosity",
       ValueKind::number,
       "Pa s",
       "dynamic viscosity mu_f; seed: water, 1.0e-3",
       "1.0e-3",
       false,
       {0.0, 10.0, true, false}},
      {"fluid.superficial_velocity",
       ValueKind::number,
       "m/s",
       "superficial velocity U of the liquid; seed: 0.030 (waves) or 0.018",
       "0.030",
       false,
       {0.0, 10.0, true, false}},

      {"base.amplitude",
       ValueKind::number,
       "m",
       "piston amplitude A; seed: 1.5 mm",
       "1.5e-3",
       false,
       {0.0, 0.1, false, false}},
      {"base.frequency",
       ValueKind::number,
       "Hz",
       "piston frequency f; seed: 2 Hz",
       "2.0",
       false,
       {0.0, 1000.0, true, false}},

      {"channel.width",
       ValueKind::number,
       "m",
       "channel width; seed: 2 cm",
       "0.02",
       false,
       {0.0, 10.0, true, false}},

      {"channel.depth",
       ValueKind::number,
       "m",
       "slab depth W of the 2D bed; absent: W = particles.diameter (PHYSICS.md §4)",
       "",
       true,
       {0.0, 10.0, true, false}},

      {"twofluid.boundary",
       ValueKind::string,
       "",
       "piston: the forced finite bed with a free surface (the seed case); periodic: a "
       "periodic column of length twofluid.length (temporal problem)",
       "\"piston\"",
       false,
       {},
       {"piston", "periodic"}},
      {"twofluid.scheme",
       ValueKind::string,
       "",
       "muscl: van Leer-limited upwind mass flux, van Albada-limited upwind drag state, no "
       "oscillation at steep fronts (default); "
       "central2: the scipy anchor's scheme; central4: fourth order, for smooth problems",
       "\"muscl\"",
       false,
       {},
       {"muscl", "central2", "central4"}},
      {"twofluid.cells",
       ValueKind::integer,
       "",
       "grid cells; default 256 (1.2 mm at the seed bed's "
       "default domain, about one bead)",
       "256",
       false,
       {8.0, 1e6, false, false}},
      {"twofluid.length",
       ValueKind::number,
       "m",
       "domain length; absent: twice the uniform bed height (piston) or 0.05 m, the anchors' "
       "period (periodic); at least 10 particle diameters (periodic: its longest wave)",
       "",
       true,
       {0.0, 100.0, true, false}},
      {"twofluid.dilute_floor",
       ValueKind::number,
       "",
       "phi_min: particle pressure and viscosity act per particle as 1/(phi + phi_min), off where "
       "phi << phi_min (the atmosphere above the bed); default 1e-6: changes the bed's momentum "
       "balance by ~1e-6 relative, keeps the empty cells from behaving as an expanding gas; 0 only "
       "on a periodic column (above a piston bed the empty cells' velocity would be undefined)",
       "1e-6",
       false,
       {0.0, 1e-2, false, false}},
      {"twofluid.method",
       ValueKind::string,
       "",
       "time integration: CVODE BDF with sparse (KLU) Jacobian, ARKODE IMEX, ARKODE explicit",
       "\"cvode-bdf\"",
       false,
       {},
       {"cvode-bdf", "arkode-imex", "arkode-erk"}},
      {"twofluid.relative_tolerance",
       ValueKind::number,
       "",
       "integrator relative tolerance; default 1e-6 (the anchor's); at least 1e-14 (~50 ulp: "
       "below, the error test cannot be met in double precision) and at most 1e-2 (above, the "
       "step control no longer keeps phi in [0, phi_max); found by tests/stress at 0.1)",
       "1e-6",
       false,
       {1e-14, 1e-2, false, false}},
      {"twofluid.absolute_tolerance",
       ValueKind::number,
       "",
       "integrator absolute tolerance on phi and v [m/s]; default 1e-9 (the anchor's); at least "
       "1e-16 (the spacing of doubles near 1: below, a component at 0, as v above the bed, must "
       "be computed exactly; 5e-324 made the error weights infinite) and at most 1e-3 (above, "
       "the error test does not see a wave of the linear regime's 1e-3 in phi, and phi leaves "
       "[0, phi_max]; found by tests/stress at 0.88 and 1)",
       "1e-9",
       false,
       {1e-16, 1e-3, false, false}},
      {"twofluid.end_time",
       ValueKind::number,
       "s",
       "simulated time; default 10 s (20 cycles at 2 Hz)",
       "10.0",
       false,
       {0.0, 1e6, true, false}},
      {"twofluid.output_interval",
       ValueKind::number,
       "s",
       "field and probe output interval; default 0.01 s (50 samples per 2 Hz cycle)",
       "0.01",
       false,
       {0.0, 1e6, true, false}},
      {"twofluid.checkpoint_interval", ValueKind::number, "s",
       "checkpoint interval, a whole number of output intervals; 0: none. Each checkpoint "
       "rewrites fields.csv and probes.csv (a kill loses at most one interval) and restarts "
       "the integrator there (the price of a bitwise restart, twofluid/run.hpp). Default 1 s "
       "(2 cycles at 2 Hz): a kill loses at most a tenth of the default 10 s run; measured on "
       "the seed scene against 0: 17642 steps instead of 17882 (restarts cost no steps here), "
       "3.6 s of wall time instead of 3.3 s (the 11 rewrites of fields.csv, 13 MB at the end)",
       "1.0", false, non_negative},
      {"twofluid.fixed_step",
       ValueKind::number,
       "s",
       "ARKODE only: > 0 fixes the time step (order and stability studies; no error control); "
       "default 0: adaptive steps from the tolerances",
       "0.0",
       false,
       {0.0, 1.0, false, false},
       {},
       {"twofluid.method", {"arkode-imex", "arkode-erk"}}},
      {"twofluid.probe_heights",
       ValueKind::number_list,
       "m",
       "probe heights above the mean piston position (lab frame); default 5 cm, the seed's band "
       "(the list [0.05] on a piston column too short for it: half the bed height)",
       "[0.05]",
       false,
       {0.0, 100.0, false, false}},
      {"twofluid.initial_amplitude",
       ValueKind::number,
       "",
       "periodic: amplitude of the cosine perturbation of phi0 at t = 0; default 0 (uniform)",
       "0.0",
       false,
       {0.0, 0.5, false, false}},
      {"twofluid.initial_mode",
       ValueKind::integer,
       "",
       "periodic: its mode number; default 1",
       "1",
       false,
       {0.0, 1e6, false, false}},

      {"closures.drag",
       ValueKind::string,
       "",
       "drag law: Di Felice (PHYSICS.md §3) or Richardson-Zaki (linear in the slip)",
       "\"difelice\"",
       false,
       {},
       {"difelice", "richardson-zaki"}},
      {"closures.richardson_zaki_exponent",
       ValueKind::number,
       "",
       "Richardson-Zaki exponent n; absent: from the Richardson & Zaki (1954) correlation at "
       "the Di Felice terminal Reynolds number",
       "",
       true,
       {0.0, 20.0, true, false},
       {},
       {"closures.drag", {"richardson-zaki"}}},
      {"closures.added_mass",
       ValueKind::number,
       "",
       "added-mass coefficient C; default 0: model A of the seed carries none (PHYSICS.md §3 "
       "makes it optional; 0.5 is the isolated-sphere value); the CFD-DEM, twofluid and the "
       "linear stability use the same C (common/fluid_forces.hpp: m_a = C rho_f V_p / eps)",
       "0.0",
       false,
       {0.0, 10.0, false, false}},
      {"closures.fluid_inertia", ValueKind::boolean, "",
       "keep the fluid inertia terms (rho_2' of PHYSICS.md §6); false: rho_2' = 0", "true"},
      {"closures.packing_fraction",
       ValueKind::number,
       "",
       "solid fraction phi_max at which diverging closures diverge; default 0.64, random "
       "close packing of monodisperse spheres",
       "0.64",
       false,
       {0.0, 1.0, true, true}},

      {"closures.particle_pressure.model",
       ValueKind::string,
       "",
       "linear: P_p = P' phi (linear checks only, PHYSICS.md §5); contact: P_p = "
       "contact_scale phi/(phi_max - phi) (diverges at packing); kinetic: P_p = "
       "scale phi (1 - phi/phi_max)^exponent (fluctuation pressure that dies at packing, "
       "non-monotonic); kinetic-contact: kinetic + contact (diverges at packing, can be "
       "non-monotonic below it); default linear, the local analysis' reference case",
       "\"linear\"",
       false,
       {},
       {"linear", "contact", "kinetic", "kinetic-contact"}},
      {"closures.particle_pressure.slope",
       ValueKind::number,
       "Pa",
       "P' = dP_p/dphi of the linear model; default 3 Pa, the anchors' benchmark case "
       "(U = 0.03 m/s, mu_p = 1 Pa s)",
       "3.0",
       false,
       non_negative,
       {},
       {"closures.particle_pressure.model", {"linear"}}},
      {"closures.particle_pressure.scale",
       ValueKind::number,
       "Pa",
       "prefactor of the kinetic part (no default: a fitted or stated value)",
       "",
       false,
       positive,
       {},
       {"closures.particle_pressure.model", {"kinetic", "kinetic-contact"}}},
      {"closures.particle_pressure.exponent",
       ValueKind::number,
       "",
       "exponent of (1 - phi/phi_max) in the kinetic part (no default)",
       "",
       false,
       {0.0, 20.0, true, false},
       {},
       {"closures.particle_pressure.model", {"kinetic", "kinetic-contact"}}},
      {"closures.particle_pressure.contact_scale",
       ValueKind::number,
       "Pa",
       "prefactor of the contact part phi/(phi_max - phi) (no default)",
       "",
       false,
       non_negative,
       {},
       {"closures.particle_pressure.model", {"contact", "kinetic-contact"}}},

      {"closures.particle_viscosity.model",
       ValueKind::string,
       "",
       "constant: mu_p = value; divergent: mu_p = value (1 - phi/phi_max)^-exponent",
       "\"constant\"",
       false,
       {},
       {"constant", "divergent"}},
      {"closures.particle_viscosity.value", ValueKind::number, "Pa s",
       "mu_p (constant) or its phi -> 0 limit (divergent); default 1 Pa s, the anchors' "
       "benchmark case",
       "1.0", false, positive},
      {"closures.particle_viscosity.exponent",
       ValueKind::number,
       "",
       "divergence exponent; default 2, the Quemada (1977) form",
       "2.0",
       false,
       {0.0, 20.0, true, false},
       {},
       {"closures.particle_viscosity.model", {"divergent"}}},
  };
}

}  // namespace voidwave
