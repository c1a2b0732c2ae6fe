// Verification of the DEM core against analytic solutions (PHYSICS.md §2):
// free fall and rebound, restitution and contact duration (wall and particle–particle),
// energy conservation, slip-to-roll, oblique impacts against rigid-body impact theory,
// and lift-off of a dry bed on a vibrating piston.
//
// Error sources that set the tolerances below:
//  - velocity Verlet evaluates the dashpot with half-step velocities, which biases the
//    restitution by O(dt/t_c) (LAMMPS anchor: e = 0.888 for 0.9 at t_c/dt = 16);
//  - contact start and end are resolved to one step: durations carry ±dt;
//  - gravity acting during a contact changes the rebound speed by ~g t_c.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "voidwave/dem/initial_conditions.hpp"
#include "voidwave/dem/parameters.hpp"
#include "voidwave/dem/system.hpp"

namespace vd = voidwave::dem;

namespace {

constexpr double kD = 1.0e-3;
constexpr double kR = 0.5 * kD;

vd::DemParameters test_parameters(double restitution, double friction, double gravity) {
  vd::DemParameters p;
  p.particles = {kD, 2500.0};
  p.contact.normal_stiffness = 1000.0;
  p.contact.restitution = restitution;
  p.contact.friction_coefficient = friction;
  p.container = {0.02, 0.05};
  p.integration.gravity = gravity;
  p.integration.steps_per_collision = 200.0;
  return p;
}

// A single particle's normal impact on the base: returns measured (e, duration).
struct Impact {
  double restitution;
  double duration;  // [s]
};

Impact wall_impact(double e) {
  auto p = test_parameters(e, 0.0, 0.0);
  p.integration.steps_per_collision = 1000.0;
  vd::ParticleSet s;
  s.add(0.01, kR + 1.0e-6);
  s.velocity_z = {-0.1};
  vd::DemSystem sys(p, s, {1, 1000000});
  std::int64_t in_contact = 0;
  for (int k = 0; k < 100000; ++k) {
    sys.run(1);
    const double z = sys.particles().z[0];
    if (z < kR) {
      ++in_contact;
    } else if (in_contact > 0) {
      break;
    }
  }
  return {sys.particles().velocity_z[0] / 0.1,
          static_cast<double>(in_contact) * sys.constants().time_step};
}

Impact pair_impact(double e, double steps_per_collision = 1000.0) {
  auto p = test_parameters(e, 0.0, 0.0);
  p.integration.steps_per_collision = steps_per_collision;
  vd::ParticleSet s;
  s.add(0.0095, 0.01);
  s.add(0.0105 + 1.0e-6, 0.01);
  s.velocity_x = {0.05, -0.05};
  vd::DemSystem sys(p, s, {1, 1000000});
  std::int64_t in_contact = 0;
  for (int k = 0; k < 100000; ++k) {
    sys.run(1);
    const auto q = sys.particles();
    if (q.x[1] - q.x[0] < kD) {
      ++in_contact;
    } else if (in_contact > 0) {
      break;
    }
  }
  const auto q = sys.particles();
  return {(q.velocity_x[1] - q.velocity_x[0]) / 0.1,
          static_cast<double>(in_contact) * sys.constants().time_step};
}

}  // namespace

TEST(DemVerification, RestitutionAndDurationOnWall) {
  for (int k = 1; k <= 10; ++k) {
    const double e = 0.1 * k;
    const auto impact = wall_impact(e);
    auto pc = test_parameters(e, 0.0, 0.0);
    pc.integration.steps_per_collision = 1000.0;
    const auto c = vd::derive_contact_constants(pc);
    std::printf("wall e_in=%.2f e_out=%.6f  duration/t_c=%.6f (t_c/dt=%.1f)\n", e,
                impact.restitution, impact.duration / c.collision_time_wall,
                c.collision_time_wall / c.time_step);
    // The dashpot force η_n v jumps at contact start and end; resolved to one step each
    // jump shifts the impulse by up to η_n v dt, i.e. e by up to 2|ln e|/N with
    // N = t_c/dt (η_n dt/m_eff = 2|ln e|/N). Measured |Δe| <= 5e-4 at N = 1414.
    const double n_steps = c.collision_time_wall / c.time_step;
    EXPECT_NEAR(impact.restitution, e, 2.0 * std::abs(std::log(e)) / n_steps + 1e-5) << "e = " << e;
    // Duration counted in whole steps: ±1 step; 2 steps of margin.
    EXPECT_NEAR(impact.duration / c.collision_time_wall, 1.0,
                2.0 * c.time_step / c.collision_time_wall)
        << "e = " << e;
  }
}

TEST(DemVerification, RestitutionAndDurationBetweenParticles) {
  for (int k = 1; k <= 10; ++k) {
    const double e = 0.1 * k;
    const auto impact = pair_impact(e);
    auto pc = test_parameters(e, 0.0, 0.0);
    pc.integration.steps_per_collision = 1000.0;
    const auto c = vd::derive_contact_constants(pc);
    std::printf("pair e_in=%.2f e_out=%.6f  duration/t_c=%.6f (t_c/dt=%.1f)\n", e,
                impact.restitution, impact.duration / c.collision_time_particle,
                c.steps_per_collision);
    // Bound as on the wall (2|ln e|/N); measured |Δe| <= 7.1e-4 at N = 1000.
    EXPECT_NEAR(impact.restitution, e, 2.0 * std::abs(std::log(e)) / c.steps_per_collision + 1e-5)
        << "e = " << e;
    EXPECT_NEAR(impact.duration / c.collision_time_particle, 1.0, 2.0 / c.steps_per_collision)
        << "e = " << e;
  }
}

// The restitution at the DEM steps in use (issue 18: N = t_c/dt = 20, PHYSICS.md §2's bound,
// 30 and 50): a head-on pair at e = 0.9 (the seed's) and at 0.5. The bias is the dashpot's
// step error, bounded by 2|ln e|/N as above: at N = 20, 0.0105 for e = 0.9 (1.2 %) and 0.069
// for 0.5. Measured: e = 0.9 gives 0.89906 at N = 20, 0.89959 at 30, 0.89962 at 50 (-0.10 %,
// -0.05 %, -0.04 %); e = 0.5 gives 0.4801, 0.4877, 0.5069 (-4.0 %, -2.5 %, +1.4 %).
TEST(DemVerification, RestitutionAtTheDemStepsInUse) {
  for (const double n : {20.0, 30.0, 50.0}) {
    for (const double e : {0.5, 0.9}) {
      const auto impact = pair_impact(e, n);
      std::printf("pair N=%.0f e_in=%.2f e_out=%.6f\n", n, e, impact.restitution);
      EXPECT_NEAR(impact.restitution, e, 2.0 * std::abs(std::log(e)) / n)
          << "N = " << n << ", e = " << e;
    }
  }
}

TEST(DemVerification, FreeFallAndBounceHeights) {
  const double e = 0.8, h0 = 0.02, g = 9.81;
  auto p = test_parameters(e, 0.0, g);
  p.contact.normal_stiffness = 0.0;
  p.contact.collision_time = 2.0e-5;  // g t_c,wall / v_impact ≈ 5e-4 to 1.1e-3
  p.integration.steps_per_collision = 100.0;
  vd::ParticleSet s;
  s.add(0.01, h0);
  vd::DemSystem sys(p, s, {1, 1000000});
  const double dt = sys.constants().time_step;

  std::vector<double> apex;       // apex heights after each bounce
  std::vector<double> v_impact;   // speed at contact start
  std::vector<double> v_rebound;  // speed at contact end
  bool contact = false;
  double apex_z = 0.0, last_vz = 0.0;
  while (apex.size() < 4) {
    // Far from the wall a 100-step chunk moves the particle by < 2e-5 m: no contact is
    // missed and the apex (sampled every 100 steps) is off by ½g(50 dt)² ≈ 1e-10 m.
    const auto q = sys.particles();
    const double gap = q.z[0] - kR;
    sys.run(gap > 1.0e-4 ? 100 : 1);
    const auto n = sys.particles();
    const double z = n.z[0], vz = n.velocity_z[0];
    if (!contact && z < kR) {
      contact = true;
      v_impact.push_back(-last_vz);
      if (!v_rebound.empty()) apex.push_back(apex_z);
    } else if (contact && z >= kR) {
      contact = false;
      v_rebound.push_back(vz);
      apex_z = 0.0;
    }
    apex_z = std::max(apex_z, z);
    last_vz = vz;
  }
  (void)dt;
  // Free flight under constant gravity is integrated exactly by velocity Verlet; the
  // impact speed differs from √(2g(h0−r)) only by the one-step resolution of the
  // contact start (≤ g dt / v ≈ 1e-6 relative).
  EXPECT_NEAR(v_impact[0] / std::sqrt(2.0 * g * (h0 - kR)), 1.0, 1e-5);
  for (std::size_t k = 0; k < v_rebound.size(); ++k) {
    std::printf("bounce %zu: v_in=%.6f v_out=%.6f ratio=%.6f\n", k, v_impact[k], v_rebound[k],
                v_rebound[k] / v_impact[k]);
    // Step-resolution bound 2|ln e|/N = 0.32 % relative at N = t_c,wall/dt = 141, plus
    // gravity during the contact, g t_c,wall/v <= 1.1e-3: 1 % allowed; measured <= 0.23 %.
    EXPECT_NEAR(v_rebound[k] / v_impact[k] / e, 1.0, 0.01);
  }
  for (std::size_t k = 0; k < apex.size(); ++k) {
    const double expected = (h0 - kR) * std::pow(e, 2.0 * (k + 1)) + kR;
    std::printf("apex %zu: %.7f m expected %.7f m\n", k + 1, apex[k], expected);
    // h_k − r = (h0 − r)e^(2k): the relative error of (h−r) is twice that of e per bounce,
    // compounded over k bounces: k % allowed; measured <= 0.3 %.
    EXPECT_NEAR((apex[k] - kR) / (expected - kR), 1.0, 0.01 * (k + 1));
  }
}

TEST(DemVerification, EnergyConservedWithoutDissipation) {
  // 40 frictionless elastic spheres in a 1 cm box with gravity: thousands of particle and
  // wall collisions. Velocity Verlet is symplectic; the kink of the force at δ = 0 gives
  // each collision an energy error of random sign that shrinks with dt/t_c.
  auto p = test_parameters(1.0, 0.0, 9.81);
  p.container = {0.01, 0.05};
  p.integration.steps_per_collision = 100.0;
  vd::LatticeParameters l;
  l.count = 40;
  l.columns = 6;
  l.pitch = 1.6e-3;
  l.first_x = 0.8e-3;
  l.first_z = 2.0e-3;
  l.jitter = 2.0e-4;
  auto s = vd::loose_lattice(l);
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.velocity_x[i] = 0.3 * std::sin(1.7 * static_cast<double>(i) + 0.3);
    s.velocity_z[i] = 0.3 * std::cos(2.3 * static_cast<double>(i) + 0.1);
  }
  vd::DemSystem sys(p, s, {1, 1000});
  const double e0 = sys.energies().total();
  const double k0 = sys.energies().kinetic();
  std::int64_t collisions = 0, last_contacts = 0;
  double worst = 0.0;
  const std::int64_t steps = static_cast<std::int64_t>(0.3 / sys.constants().time_step);
  for (std::int64_t k = 0; k < steps; k += 10) {
    sys.run(10);
    const auto c = sys.contact_statistics();
    const std::int64_t contacts =
        c.particle_contacts + c.left_wall_contacts + c.right_wall_contacts + c.base_contacts;
    collisions += std::max<std::int64_t>(0, contacts - last_contacts);
    last_contacts = contacts;
    worst = std::max(worst, std::abs(sys.energies().total() - e0));
  }
  std::printf("collisions >= %lld, max |E - E0| / KE0 = %.3e\n", static_cast<long long>(collisions),
              worst / k0);
  EXPECT_GT(collisions, 1000);
  // Max over the run of |E − E0|/KE0, measured for t_c/dt = 25, 50, 100, 200:
  // 1.0e-3, 1.2e-3, 1.2e-4, 3.9e-5 (dominated by the few worst collisions, so the
  // decrease is noisy but faster than first order). Bound at t_c/dt = 100: 1e-3.
  EXPECT_LT(worst / k0, 1.0e-3);
}

TEST(DemVerification, SlipToRollOnFlatWall) {
  // Rigid-body solution (sphere, I = 2/5 m r²), sliding friction μ m g until rolling:
  //   t_roll = 2 v0/(7 μ g),  v_final = 5/7 v0,  x(t_roll) − x0 = 12 v0²/(49 μ g).
  const double mu = 0.3, g = 9.81, v0 = 0.1;
  auto p = test_parameters(0.5, mu, g);
  p.contact.normal_stiffness = 0.0;
  p.contact.collision_time = 2.0e-5;
  p.integration.steps_per_collision = 50.0;
  p.integration.initial_overlap_tolerance = 1.0e-6;
  p.container = {0.05, 0.05};
  const auto c = vd::derive_contact_constants(p);
  const double m = vd::particle_mass(p.particles);
  vd::ParticleSet s;
  const double x0 = 0.005;
  s.add(x0, kR - m * g / c.normal_stiffness);  // static overlap under gravity: no bounce
  s.velocity_x = {v0};
  vd::DemSystem sys(p, s, {1, 1000000});
  const double dt = c.time_step;
  const double t_roll = 2.0 * v0 / (7.0 * mu * g);
  const auto roll_step = static_cast<std::int64_t>(std::llround(t_roll / dt));
  double t_measured = -1.0, x_at_roll = 0.0;
  for (std::int64_t k = 1; k <= 3 * roll_step; ++k) {
    sys.run(1);
    const auto q = sys.particles();
    const double slip = q.velocity_x[0] - q.spin[0] * kR;
    if (t_measured < 0.0 && slip < 1.0e-3 * v0) t_measured = sys.time();
    if (k == roll_step) x_at_roll = q.x[0];
  }
  const auto q = sys.particles();
  std::printf(
      "t_roll %.6e s (rigid %.6e), x(t_roll)-x0 %.6e m (rigid %.6e), v_end/v0 %.6f "
      "(5/7 = %.6f), spin*r/v0 %.6f\n",
      t_measured, t_roll, x_at_roll - x0, 12.0 * v0 * v0 / (49.0 * mu * g), q.velocity_x[0] / v0,
      5.0 / 7.0, q.spin[0] * kR / v0);
  // The slip falls linearly at 3.5 μ g; the 1e-3 v0 threshold is reached 1e-3 t_roll
  // early, and the tangential spring needs ~t_c ≈ 2e-3 t_roll to engage: 1 % tolerance.
  EXPECT_NEAR(t_measured / t_roll, 1.0, 0.01);
  // Distance: integral of the same velocity history, errors of the same size.
  EXPECT_NEAR((x_at_roll - x0) / (12.0 * v0 * v0 / (49.0 * mu * g)), 1.0, 0.01);
  // After the roll onset only the damped tangential spring oscillation remains
  // (amplitude ≪ 1e-3 v0 after 2 t_roll ≫ t_c): 0.2 %.
  EXPECT_NEAR(q.velocity_x[0] / v0, 5.0 / 7.0, 0.002);
  EXPECT_NEAR(q.spin[0] * kR / v0, 5.0 / 7.0, 0.002);
}

namespace {

struct Oblique {
  double normal;      // v_n' / v_n0
  double tangential;  // v_t' / v_t0
  double spin;        // ω' r / v_t0
};

// Sphere hitting the base with normal speed vn0 and tangential speed vt0, no spin, no
// gravity.
Oblique oblique_impact(double e, double mu, double tangential_damping_ratio, double vn0,
                       double vt0) {
  auto p = test_parameters(e, mu, 0.0);
  p.contact.tangential_damping_ratio = tangential_damping_ratio;
  p.container = {0.05, 0.05};
  vd::ParticleSet s;
  s.add(0.02, kR + 1.0e-7);
  s.velocity_x = {vt0};
  s.velocity_z = {-vn0};
  vd::DemSystem sys(p, s, {1, 1000000});
  bool touched = false;
  for (int k = 0; k < 100000; ++k) {
    sys.run(1);
    const double z = sys.particles().z[0];
    if (z < kR) touched = true;
    if (touched && z >= kR) break;
  }
  const auto q = sys.particles();
  return {q.velocity_z[0] / vn0, q.velocity_x[0] / vt0, q.spin[0] * kR / vt0};
}

}  // namespace

TEST(DemVerification, ObliqueImpactsMatchRigidBodyTheory) {
  // Rigid-body impact of a sphere (Walton 1993; Maw, Barber & Fawcett 1976), impact
  // ratio ψ = v_t0/v_n0, normal restitution e, tangential restitution β of the contact
  // point velocity in a sticking impact:
  //   gross sliding (ψ >= ψ_c = 7μ(1+e)/(2(1+β))): v_t' = v_t0 − μ(1+e)v_n0,
  //                                               ω'r = 5/2 μ(1+e) v_n0;
  //   sticking (ψ < ψ_c): v_t' = v_t0 (1 − 2(1+β)/7),  ω'r = 5/7 (1+β) v_t0.
  // The linear spring with k_t/k_n = 2/7 has the tangential period of the normal one
  // (1/m_t = 1/m + r²/I = 7/(2m)), so without tangential damping and with e = 1 the
  // contact point velocity is exactly reversed, β = 1, and f_t/f_n stays (2/7)ψ
  // throughout: the model sticks for ψ < 3.5μ = ψ_c, as the theory says.
  const double mu = 0.4, vn0 = 0.1;
  const double psi_c = 3.5 * mu;
  for (const double ratio : {0.3, 0.9}) {  // sticking
    const double vt0 = ratio * psi_c * vn0;
    const auto r = oblique_impact(1.0, mu, 0.0, vn0, vt0);
    std::printf("stick psi/psi_c=%.2f: vn'=%.6f vt'/vt0=%.6f (3/7=%.6f) w'r/vt0=%.6f (10/7=%.6f)\n",
                ratio, r.normal, r.tangential, 3.0 / 7.0, r.spin, 10.0 / 7.0);
    // O(dt/t_c) phase error of the tangential oscillation with t_c/dt = 283: 0.5 %.
    EXPECT_NEAR(r.normal, 1.0, 0.005);
    EXPECT_NEAR(r.tangential, 3.0 / 7.0, 0.005);
    EXPECT_NEAR(r.spin, 10.0 / 7.0, 0.005);
  }
  // Gross sliding: ψ >= 7μ keeps the contact point sliding forward during the whole
  // contact for the spring model too; e = 0.9 with the default tangential damping.
  for (const double ratio : {2.5, 5.0}) {
    const double e = 0.9;
    const double vt0 = ratio * psi_c * vn0;
    const auto r = oblique_impact(e, mu, 0.5, vn0, vt0);
    const double vt_theory = 1.0 - mu * (1.0 + e) * vn0 / vt0;
    const double spin_theory = 2.5 * mu * (1.0 + e) * vn0 / vt0;
    std::printf("slide psi/psi_c=%.2f: vn'=%.6f vt'/vt0=%.6f (%.6f) w'r/vt0=%.6f (%.6f)\n", ratio,
                r.normal, r.tangential, vt_theory, r.spin, spin_theory);
    // The Coulomb cap uses |f_n|, and the dashpot makes f_n attractive just before
    // separation, which adds a little tangential impulse (measured 0.2 % of the change).
    EXPECT_NEAR(r.normal, e, 0.01 * e);
    EXPECT_NEAR(r.tangential, vt_theory, 0.01 * (1.0 - vt_theory));
    EXPECT_NEAR(r.spin, spin_theory, 0.01 * spin_theory);
  }
}

namespace {

// Fraction of the last `cycles` piston periods without any particle touching the piston,
// and the piston phase ωt (mod 2π) at the first loss of contact.
struct LiftOff {
  double airborne_fraction;
  double phase;
};

LiftOff vibrate(double gamma) {
  const double f = 10.0, omega = 2.0 * vd::kPi * f, g = 9.81;
  auto p = test_parameters(0.5, 0.3, g);
  p.container = {0.01, 0.05};
  p.integration.steps_per_collision = 25.0;
  vd::LatticeParameters l;
  l.count = 45;
  l.columns = 9;
  l.pitch = 1.05e-3;
  l.first_x = 0.6e-3;
  l.first_z = 0.6e-3;
  l.jitter = 2.0e-5;
  vd::DemSystem sys(p, vd::loose_lattice(l), {1, 1000});
  const auto settled = vd::settle(sys, {1.0e-12, 5000, 40});
  EXPECT_TRUE(settled.settled);
  sys.start_piston({gamma * g / (omega * omega), f});
  const double t_on = sys.time();
  const double period = 1.0 / f;
  const auto steps_per_period = static_cast<std::int64_t>(period / sys.constants().time_step);
  sys.run(steps_per_period);  // one period of transient
  // Single bottom particles rattle (short lifts and landings); the bed's lift-off is
  // the start of the longest airborne interval.
  std::int64_t airborne = 0, total = 0, run_length = 0, longest = 0;
  double phase = -1.0, run_phase = 0.0;
  for (std::int64_t k = 0; k < 3 * steps_per_period; ++k) {
    sys.run(1);
    ++total;
    if (sys.contact_statistics().base_contacts == 0) {
      ++airborne;
      if (run_length++ == 0) run_phase = std::fmod(omega * (sys.time() - t_on), 2.0 * vd::kPi);
      if (run_length > longest) {
        longest = run_length;
        phase = run_phase;
      }
    } else {
      run_length = 0;
    }
  }
  return {static_cast<double>(airborne) / static_cast<double>(total), phase};
}

}  // namespace

TEST(DemVerification, DryBedLiftsOffIffGammaAboveOne) {
  // Rigid bed on a piston z_b = A sin ωt (acceleration −Aω² sin ωt): the piston pulls
  // away when its downward acceleration exceeds g, i.e. iff Γ = Aω²/g > 1, first at the
  // phase ωt = asin(1/Γ).
  const auto below = vibrate(0.8);
  const auto just_below = vibrate(0.95);
  const auto just_above = vibrate(1.05);
  const auto above = vibrate(1.5);
  std::printf(
      "airborne fraction: Gamma=0.8: %.4f, 0.95: %.4f, 1.05: %.4f, 1.5: %.4f; lift-off "
      "phase at 1.5: %.4f rad (rigid asin(1/1.5) = %.4f)\n",
      below.airborne_fraction, just_below.airborne_fraction, just_above.airborne_fraction,
      above.airborne_fraction, above.phase, std::asin(1.0 / 1.5));
  // Below Γ = 1 the bed never loses the piston (a soft bed could in principle lift
  // early through its own resonance; its contact frequency ~ 1/t_c = 12 kHz is far from
  // 10 Hz, so the threshold stays sharp).
  EXPECT_EQ(below.airborne_fraction, 0.0);
  EXPECT_EQ(just_below.airborne_fraction, 0.0);
  // Above it the bed flies for a finite part of each cycle: measured 0.19 at Γ = 1.05 and
  // 0.56 at Γ = 1.5 (rigid free flight at Γ = 1.5: ≈ 0.5 of a period).
  EXPECT_GT(just_above.airborne_fraction, 0.05);
  EXPECT_GT(above.airborne_fraction, 0.3);
  // Lift-off phase: the rigid value plus the lag of the compliant bed (its contacts
  // unload over a few t_c = 8e-5 s = 0.005 rad) and the rattling of single particles;
  // measured +0.02 to +0.03 rad; 0.1 rad allowed.
  EXPECT_NEAR(above.phase, std::asin(1.0 / 1.5), 0.1);
}

// The LAMMPS anchor's contact settings (params.lmp) for the two-body checks: k_n = 1000 N/m,
// e = 0.9, mu = 0.3, dt = 5e-6 s, no gravity, a 2 cm box.
static vd::DemParameters lammps_anchor_two_body_parameters() {
  vd::DemParameters p;
  p.contact.normal_stiffness = 1000.0;
  p.contact.restitution = 0.9;
  p.contact.friction_coefficient = 0.3;
  p.container = {0.02, 0.02};
  p.integration.time_step = 5.0e-6;
  p.integration.gravity = 0.0;
  return p;
}

TEST(DemVerification, MatchesLammpsAnchorRestitution) {
  // ../shared/anchors/lammps/in.restitution: k_n = 1000 N/m, e = 0.9, μ = 0.3,
  // dt = 5e-6 s (t_c/dt = 16), head-on pair at ±0.05 m/s and a wall impact at 0.05 m/s,
  // 6000 steps. LAMMPS (gran/hooke/history, nve/sphere, Debian 12 build) prints
  // e_pp = 0.88818916396281122339, e_wall = 0.89902812589310354685. Same law, same
  // velocity Verlet: agreement to round-off (measured 1e-15); 1e-12 allowed.
  const vd::DemParameters p = lammps_anchor_two_body_parameters();
  vd::ParticleSet s;
  s.add(0.008, 0.010);
  s.add(0.0105, 0.010);
  s.add(0.015, 0.0012);
  s.velocity_x = {0.05, -0.05, 0.0};
  s.velocity_z = {0.0, 0.0, -0.05};
  vd::DemSystem sys(p, s, {1, 100});
  EXPECT_EQ(sys.constants().warnings.size(), 1u);  // t_c/dt = 16 < 20
  sys.run(6000);
  const auto q = sys.particles();
  EXPECT_NEAR(-q.velocity_x[0] / 0.05, 0.88818916396281122339, 1e-12);
  EXPECT_NEAR(q.velocity_z[2] / 0.05, 0.89902812589310354685, 1e-12);
}

TEST(DemVerification, MatchesLammpsObliqueImpacts) {
  // Oblique particle–particle impact with spin and two oblique wall impacts, anchor
  // parameters (k_n = 1000 N/m, e = 0.9, μ = 0.3, dt = 5e-6 s), 6000 steps, against
  // LAMMPS gran/hooke/history + wall/gran (Debian 12 lmp; input bench/dem/in.oblique).
  // LAMMPS' plane is x–y with ω_z; ours is x–z with
  // the spin about y, so spin = −ω_z. Wall impacts: same arithmetic, agreement to
  // round-off (measured 1e-16 relative); 1e-12 allowed. The pair contact rotates during
  // the impact: LAMMPS projects the shear vector onto the new tangent plane (magnitude
  // shrinks by O(Δθ²)), we rotate it; measured difference 3e-10 in velocity and 2e-8 in
  // spin (relative); 1e-6 allowed.
  const vd::DemParameters p = lammps_anchor_two_body_parameters();
  vd::ParticleSet s;
  s.add(0.008, 0.010);
  s.add(0.0105, 0.0104);
  s.add(0.015, 0.0012);
  s.add(0.004, 0.0011);
  s.velocity_x = {0.05, -0.05, 0.02, 0.2};
  s.velocity_z = {0.01, -0.02, -0.05, -0.05};
  s.spin = {0.0, -30.0, 0.0, 0.0};
  vd::DemSystem sys(p, s, {1, 100});
  sys.run(6000);
  const auto q = sys.particles();
  const double lammps[4][3] = {{-0.043959162415304134, 0.0016881215924088224, -65.64909948187676},
                               {0.043959162415304134, -0.011688121592408826, -35.649099481876775},
                               {0.0095600094622319415, 0.044951406294655182, -52.199952688840241},
                               {0.17151457811159787, 0.044951406294674159, -142.42710944201121}};
  for (int i = 0; i < 4; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double rel = i < 2 ? 1e-6 : 1e-12;
    EXPECT_NEAR(q.velocity_x[k], lammps[i][0], rel * std::abs(lammps[i][0])) << "particle " << i;
    EXPECT_NEAR(q.velocity_z[k], lammps[i][1], rel * std::abs(lammps[i][1])) << "particle " << i;
    EXPECT_NEAR(-q.spin[k], lammps[i][2], rel * std::abs(lammps[i][2])) << "particle " << i;
  }
}

TEST(DemVerification, SettledBedIndependentOfStiffness) {
  // PHYSICS.md §2: results must not depend on k_n within a documented range. A 320-
  // particle bed (the anchor's lattice, 20 rows) settled at k_n = 250, 1000, 4000 N/m
  // (dt = t_c/16 each, as in the anchor): the solid area fraction below the top two
  // layers and the coordination must agree, and the overlaps scale as m g/k_n.
  std::vector<double> phi, overlap_kn, coordination;
  for (const double kn : {250.0, 1000.0, 4000.0}) {
    vd::DemParameters p;
    p.contact.normal_stiffness = kn;
    p.contact.restitution = 0.9;
    p.contact.friction_coefficient = 0.3;
    p.container = {0.02, 0.05};
    p.integration.steps_per_collision = 16.0;
    vd::LatticeParameters l;
    l.count = 320;
    vd::DemSystem sys(p, vd::loose_lattice(l), {1, 1000});
    const auto steps = static_cast<std::int64_t>(0.01 / sys.constants().time_step);
    const auto report = vd::settle(sys, {1.0e-11, steps, 100});
    EXPECT_TRUE(report.settled);
    const auto c = sys.contact_statistics();
    const auto q = sys.particles();
    const double z_cut = c.bed_top - 2.0 * kD;
    double n_below = 0.0;
    for (const double z : q.z) n_below += z < z_cut ? 1.0 : 0.0;
    phi.push_back(n_below * vd::kPi * kR * kR / (0.02 * z_cut));
    overlap_kn.push_back(c.max_overlap * kn);
    coordination.push_back(c.coordination_with_walls);
    std::printf("k_n = %6.0f N/m: phi = %.4f, Z = %.3f, max overlap = %.3e m = %.3f %% of d\n", kn,
                phi.back(), coordination.back(), c.max_overlap, 100.0 * c.max_overlap / kD);
  }
  for (std::size_t k = 1; k < phi.size(); ++k) {
    // Settling is chaotic: each k_n gives another random packing of the same lattice.
    // Measured φ = 0.8144, 0.8244, 0.8256 (spread 1.4 %: one realisation each, so
    // packing noise and any weak trend are not separated); 3 % allowed.
    EXPECT_NEAR(phi[k] / phi[0], 1.0, 0.03);
    // Coordination including walls: measured 3.51, 3.64, 3.68; 0.3 allowed.
    EXPECT_NEAR(coordination[k], coordination[0], 0.3);
    // Overlap × k_n is the load of the most loaded contact: a property of the packing,
    // not of k_n (measured ratios 0.94, 0.69); 50 % allowed. Max overlap / d measured
    // 0.35 %, 0.081 %, 0.015 %: within the 1 % bound for k_n >= 250 N/m in this bed.
    EXPECT_NEAR(overlap_kn[k] / overlap_kn[0], 1.0, 0.5);
  }
}
