#include "voidwave/dem/parameters.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "voidwave/dem/errors.hpp"

namespace voidwave::dem {
namespace {

[[noreturn]] void fail(const std::string& field, double value, const std::string& rule) {
  std::ostringstream s;
  s.precision(17);
  s << field << " = " << value << ": " << rule;
  throw ParameterError(s.str());
}

void require(bool ok, const std::string& field, double value, const std::string& rule) {
  if (!ok) fail(field, value, rule);
}

bool finite(double v) { return std::isfinite(v); }

// The parameters' own ranges (ParameterError naming the field, its value and the rule).
void check_parameters(const DemParameters& p) {
  const auto& pp = p.particles;
  require(finite(pp.diameter) && pp.diameter > 0.0, "particles.diameter", pp.diameter,
          "must be > 0 m");
  require(finite(pp.density) && pp.density > 0.0, "particles.density", pp.density,
          "must be > 0 kg/m^3");

  const auto& c = p.contact;
  require(finite(c.restitution) && c.restitution > 0.0 && c.restitution <= 1.0,
          "contact.restitution", c.restitution, "must satisfy 0 < e <= 1");
  require(finite(c.friction_coefficient) && c.friction_coefficient >= 0.0,
          "contact.friction_coefficient", c.friction_coefficient, "must be >= 0");
  require(finite(c.cohesion) && c.cohesion >= 0.0, "contact.cohesion", c.cohesion,
          "must be >= 0 N");
  require(finite(c.tangential_stiffness_ratio) && c.tangential_stiffness_ratio > 0.0,
          "contact.tangential_stiffness_ratio", c.tangential_stiffness_ratio, "must be > 0");
  require(finite(c.tangential_damping_ratio) && c.tangential_damping_ratio >= 0.0,
          "contact.tangential_damping_ratio", c.tangential_damping_ratio, "must be >= 0");
  require(finite(c.collision_time) && c.collision_time >= 0.0, "contact.collision_time",
          c.collision_time, "must be >= 0 s (0: derive from normal_stiffness)");
  require(finite(c.normal_stiffness) && c.normal_stiffness >= 0.0, "contact.normal_stiffness",
          c.normal_stiffness, "must be >= 0 N/m (0: derive from collision_time)");
  if ((c.collision_time > 0.0) == (c.normal_stiffness > 0.0)) {
    fail("contact.collision_time", c.collision_time,
         "give exactly one of contact.collision_time and contact.normal_stiffness (the "
         "other 0); normal_stiffness = " +
             std::to_string(c.normal_stiffness));
  }

  const auto& box = p.container;
  require(finite(box.width) && box.width >= pp.diameter, "container.width", box.width,
          "must be >= particles.diameter (" + std::to_string(pp.diameter) + " m)");
  require(finite(box.height) && box.height > pp.diameter, "container.height", box.height,
          "must be > particles.diameter");

  const auto& pis = p.piston;
  require(finite(pis.amplitude) && pis.amplitude >= 0.0, "piston.amplitude", pis.amplitude,
          "must be >= 0 m");
  require(finite(pis.frequency) && pis.frequency >= 0.0, "piston.frequency", pis.frequency,
          "must be >= 0 Hz");
  require(pis.amplitude + pp.diameter < box.height, "piston.amplitude", pis.amplitude,
          "the piston top z_b = A plus one particle diameter must stay below "
          "container.height = " +
              std::to_string(box.height) + " m");

  const auto& in = p.integration;
  require(finite(in.gravity) && in.gravity >= 0.0, "integration.gravity", in.gravity,
          "must be >= 0 m/s^2");
  require(finite(in.neighbour_skin) && in.neighbour_skin > 0.0 && in.neighbour_skin <= pp.diameter,
          "integration.neighbour_skin", in.neighbour_skin,
          "must satisfy 0 < skin <= particles.diameter");
  require(finite(in.time_step) && in.time_step >= 0.0, "integration.time_step", in.time_step,
          "must be >= 0 s (0: t_c / steps_per_collision)");
  require(finite(in.steps_per_collision) && in.steps_per_collision > 0.0,
          "integration.steps_per_collision", in.steps_per_collision, "must be > 0");
  require(finite(in.initial_overlap_tolerance) && in.initial_overlap_tolerance >= 0.0 &&
              in.initial_overlap_tolerance < 0.5 * pp.diameter,
          "integration.initial_overlap_tolerance", in.initial_overlap_tolerance,
          "must satisfy 0 <= tolerance < d/2");
}

}  // namespace

double particle_mass(const ParticleProperties& p) {
  return p.density * kPi * p.diameter * p.diameter * p.diameter / 6.0;
}

double particle_moment_of_inertia(const ParticleProperties& p) {
  return particle_mass(p) * p.diameter * p.diameter / 10.0;
}

ContactConstants derive_contact_constants(const DemParameters& p) {
  check_parameters(p);
  const auto& pp = p.particles;
  const auto& c = p.contact;
  const auto& in = p.integration;

  ContactConstants k{};
  const double m = particle_mass(pp);
  const double m_pair = 0.5 * m;  // m_eff of two equal spheres
  const double log_e = std::log(c.restitution);
  const double pi2_log2 = kPi * kPi + log_e * log_e;
  k.damping_ratio = -log_e / std::sqrt(pi2_log2);
  // t_c = √(π² + ln² e) √(m_eff / k_n), the closed form of PHYSICS.md §2's
  // t_c = π / √(k_n/m_eff − (η_n/2m_eff)²) with η_n = 2ζ√(m_eff k_n).
  k.normal_stiffness = c.normal_stiffness > 0.0
                           ? c.normal_stiffness
                           : m_pair * pi2_log2 / (c.collision_time * c.collision_time);
  k.tangential_stiffness = c.tangential_stiffness_ratio * k.normal_stiffness;
  k.normal_damping_particle = 2.0 * k.damping_ratio * std::sqrt(m_pair * k.normal_stiffness);
  k.normal_damping_wall = 2.0 * k.damping_ratio * std::sqrt(m * k.normal_stiffness);
  k.tangential_damping_particle = c.tangential_damping_ratio * k.normal_damping_particle;
  k.tangential_damping_wall = c.tangential_damping_ratio * k.normal_damping_wall;
  k.collision_time_particle = std::sqrt(pi2_log2 * m_pair / k.normal_stiffness);
  k.collision_time_wall = std::sqrt(pi2_log2 * m / k.normal_stiffness);
  k.time_step =
      in.time_step > 0.0 ? in.time_step : k.collision_time_particle / in.steps_per_collision;
  k.steps_per_collision = k.collision_time_particle / k.time_step;
  // Beyond double precision (found by tests/stress: k_n = 5e-324 N/m made t_c and dt
  // infinite and the outputs NaN; k_t/k_n = 5e-324 an infinite tangential energy F^2/2k_t):
  // every derived scale must be a normal double below 1e300.
  const std::pair<const char*, double> scales[] = {
      {"normal stiffness k_n [N/m]", k.normal_stiffness},
      {"tangential stiffness k_t [N/m]", k.tangential_stiffness},
      {"collision time t_c [s]", k.collision_time_particle},
      {"time step dt [s]", k.time_step}};
  for (const auto& [name, v] : scales)
    if (!std::isnormal(v) || !(v < 1e300)) {
      std::ostringstream m;
      m.precision(6);
      m << "gives a " << name << " of " << v << " (k_n = " << k.normal_stiffness
        << " N/m, k_t = " << k.tangential_stiffness << " N/m, t_c = " << k.collision_time_particle
        << " s, dt = " << k.time_step
        << " s), beyond double precision; contact.normal_stiffness (or collision_time), "
           "contact.tangential_stiffness_ratio and integration.time_step must give scales within "
           "1e-300 to 1e300";
      fail("contact.normal_stiffness", c.normal_stiffness, m.str());
    }
  if (k.steps_per_collision < 8.0) {
    fail("integration.time_step", k.time_step,
         "t_c / dt = " + std::to_string(k.steps_per_collision) +
             " is below 8 (t_c = " + std::to_string(k.collision_time_particle) +
             " s): the contact is not resolved; use dt <= t_c / 20 (PHYSICS.md §2)");
  }
  // t_c/dt bounds the step only where the contact is underdamped: as e -> 0 the damped
  // t_c grows without bound (t_c = sqrt(pi^2 + ln^2 e) sqrt(m_eff/k_n)) while the explicit
  // scheme's limit is set by the undamped frequencies, w_n = sqrt(k_n/m_eff) and, with the
  // rolling of two spheres, w_t = sqrt(3.5 k_t/m_eff) (1 + m r^2/I = 3.5). Found by
  // tests/stress: e = 5e-324 with k_t = 10 k_n at t_c/dt = 50 had w_t dt = 88 and gained
  // energy on a still base (the energy guard stopped it). Required: w dt <= pi/8, the bound
  // t_c/dt >= 8 sets for an elastic normal contact.
  {
    const double wn = std::sqrt(k.normal_stiffness / m_pair),
                 wt = std::sqrt(3.5 * k.tangential_stiffness / m_pair);
    const double w = std::max(wn, wt);
    if (w * k.time_step > kPi / 8.0) {
      std::ostringstream m;
      m.precision(6);
      m << "w dt = " << w * k.time_step
        << " exceeds pi/8: the step does not resolve the contact's undamped "
        << (wt > wn ? "tangential (rolling)" : "normal") << " oscillation (w_n = " << wn
        << " 1/s, w_t = " << wt << " 1/s; t_c/dt = " << k.steps_per_collision
        << " counts the damped collision time, long when the restitution is small or k_t/k_n "
           "large); use "
           "dt <= "
        << kPi / (8.0 * w) << " s";
      fail("integration.time_step", k.time_step, m.str());
    }
  }
  // N as asked where it is given (t_c / (t_c / N) may round to just below it).
  if ((in.time_step > 0.0 ? k.steps_per_collision : in.steps_per_collision) < 20.0) {
    k.warnings.push_back("t_c / dt = " + std::to_string(k.steps_per_collision) +
                         " is below 20: restitution and contact duration carry O(dt/t_c) "
                         "errors (PHYSICS.md §2 asks for N >= 20)");
  }
  return k;
}

std::string describe(const ContactConstants& c) {
  std::ostringstream s;
  s.precision(6);
  s << "k_n = " << c.normal_stiffness << " N/m, k_t = " << c.tangential_stiffness
    << " N/m, zeta = " << c.damping_ratio << "\n"
    << "eta_n = " << c.normal_damping_particle << " kg/s (particle), " << c.normal_damping_wall
    << " kg/s (wall); eta_t = " << c.tangential_damping_particle << " / "
    << c.tangential_damping_wall << " kg/s\n"
    << "t_c = " << c.collision_time_particle << " s (particle), " << c.collision_time_wall
    << " s (wall); dt = " << c.time_step << " s; t_c/dt = " << c.steps_per_collision << "\n";
  for (const auto& w : c.warnings) s << "warning: " << w << "\n";
  return s.str();
}

const std::vector<DemParameterField>& dem_parameter_fields() {
  using P = DemParameters&;
  static const std::vector<DemParameterField> fields{
      {"particles.diameter", "particles.diameter", true,
       [](P p) -> double& { return p.particles.diameter; }},
      {"particles.density", "particles.density", true,
       [](P p) -> double& { return p.particles.density; }},
      {"contact.collision_time", "dem.collision_time", true,
       [](P p) -> double& { return p.contact.collision_time; }},
      {"contact.normal_stiffness", "dem.normal_stiffness", true,
       [](P p) -> double& { return p.contact.normal_stiffness; }},
      {"contact.restitution", "dem.restitution", true,
       [](P p) -> double& { return p.contact.restitution; }},
      {"contact.friction_coefficient", "dem.friction_coefficient", true,
       [](P p) -> double& { return p.contact.friction_coefficient; }},
      {"contact.cohesion", "dem.cohesion", true, [](P p) -> double& { return p.contact.cohesion; }},
      {"contact.tangential_stiffness_ratio", "dem.tangential_stiffness_ratio", true,
       [](P p) -> double& { return p.contact.tangential_stiffness_ratio; }},
      {"contact.tangential_damping_ratio", "dem.tangential_damping_ratio", true,
       [](P p) -> double& { return p.contact.tangential_damping_ratio; }},
      {"container.width", "channel.width", true, [](P p) -> double& { return p.container.width; }},
      {"container.height", "dem.container_height", true,
       [](P p) -> double& { return p.container.height; }},
      {"piston.amplitude", "base.amplitude", false,
       [](P p) -> double& { return p.piston.amplitude; }},
      {"piston.frequency", "base.frequency", false,
       [](P p) -> double& { return p.piston.frequency; }},
      {"integration.time_step", "dem.time_step", true,
       [](P p) -> double& { return p.integration.time_step; }},
      {"integration.steps_per_collision", "dem.steps_per_collision", true,
       [](P p) -> double& { return p.integration.steps_per_collision; }},
      {"integration.gravity", "", true, [](P p) -> double& { return p.integration.gravity; }},
      {"integration.neighbour_skin", "dem.neighbour_skin", true,
       [](P p) -> double& { return p.integration.neighbour_skin; }},
      {"integration.initial_overlap_tolerance", "dem.initial_overlap_tolerance", false,
       [](P p) -> double& { return p.integration.initial_overlap_tolerance; }},
  };
  return fields;
}

}  // namespace voidwave::dem
