// The volume-averaged fluid alone (PHYSICS.md §4; scheme and bounds in fluid.hpp):
//  - plane Poiseuille flow (ε = 1) developing from the uniform inflow between no-slip walls
//    converges to 6U x(W−x)/W² at second order (convergence table printed);
//  - a uniform column (ε = 0.6, free-slip walls) stays the plug flow w = U/ε with the
//    hydrostatic pressure, divergence-free to round-off;
//  - with a non-uniform voidage, steady or travelling, ∂ε/∂t + ∇·(εu) = 0 after each
//    projection to the direct solver's round-off;
//  - the Poisson pattern is analysed once, refactorised only when ε changes;
//  - bad parameters name the field, the value and the rule;
//  - the cost of one step on the seed grid (printed).
#include "voidwave/dem/fluid.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "voidwave/common/error.hpp"

namespace vd = voidwave::dem;

namespace {

constexpr double kPi = std::numbers::pi;

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const voidwave::InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

vd::FluidParameters seed_grid() {
  vd::FluidParameters p;  // defaults: 8 × 80 cells of 2.5 mm, water, U = 0.030 m/s
  return p;
}

Eigen::VectorXd uniform(const vd::FluidParameters& p, double eps) {
  return Eigen::VectorXd::Constant(p.cells_x * p.cells_z, eps);
}

// A smooth, non-uniform voidage on the grid: a travelling band in z modulated across x.
Eigen::VectorXd banded_voidage(const vd::FluidParameters& p, double time) {
  Eigen::VectorXd eps(p.cells_x * p.cells_z);
  const double width = p.cells_x * p.cell_width, height = p.cells_z * p.cell_height;
  for (int j = 0; j < p.cells_z; ++j)
    for (int i = 0; i < p.cells_x; ++i) {
      const double x = (i + 0.5) * p.cell_width, z = (j + 0.5) * p.cell_height;
      eps[i + p.cells_x * j] = 0.6 + 0.1 * std::sin(2.0 * kPi * (3.0 * z / height - 2.0 * time)) *
                                         (1.0 + 0.5 * std::cos(2.0 * kPi * x / width));
    }
  return eps;
}

struct PoiseuilleErrors {
  double velocity;  // max |w − w_exact| / max w_exact on the face row at z = 3.5 W
  double pressure;  // |∂p/∂z + ρ_f g + 12 μ U/W²| / (12 μ U/W²) between z = 3 W and 3.5 W
};

// Poiseuille: velocity and pressure-gradient errors after
// t = 1.5 W²/ν from the plug flow. Channel W = 1 cm, length 5 W, ν = 1e-3 m²/s
// (Re = UW/ν = 0.1), cells dx × 2dx (the developed flow has no z-dependence).
PoiseuilleErrors poiseuille_errors(int n) {
  vd::FluidParameters p;
  const double width = 0.01;
  p.suspension.fluid_viscosity = 1.0;  // ρ_f = 1000: ν = 1e-3 m²/s
  p.superficial_velocity = 0.01;
  p.cells_x = n;
  p.cells_z = 5 * n / 2;
  p.cell_width = width / n;
  p.cell_height = 2.0 * width / n;
  p.side_walls = vd::SideWallCondition::no_slip;
  p.time_step = 0.9 * vd::viscous_time_step_bound(p);
  vd::FluidSolver fluid(p, uniform(p, 1.0));
  const double nu = p.suspension.fluid_viscosity / p.suspension.fluid_density;
  const auto steps = static_cast<int>(std::ceil(1.5 * width * width / nu / p.time_step));
  for (int k = 0; k < steps; ++k) fluid.step();
  const int row = static_cast<int>(std::lround(3.5 * width / p.cell_height));
  const double peak = 1.5 * p.superficial_velocity;
  double error = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = (i + 0.5) * p.cell_width;
    const double exact = 6.0 * p.superficial_velocity * x * (width - x) / (width * width);
    error = std::max(error, std::abs(fluid.z_velocity()[fluid.z_face_index(i, row)] - exact));
  }
  // Mass: the discrete flux through every row is U W to round-off, whatever the profile.
  EXPECT_LT(fluid.mass_residual(), 1e-9);
  // Pressure gradient from cell rows straddling z = 3 W and 3.5 W (centres, at the same i).
  const int low = static_cast<int>(std::lround(3.0 * width / p.cell_height));
  const double gradient =
      (fluid.pressure()[fluid.cell_index(0, row)] - fluid.pressure()[fluid.cell_index(0, low)]) /
      ((row - low) * p.cell_height);
  const double viscous =
      12.0 * p.suspension.fluid_viscosity * p.superficial_velocity / (width * width);
  const double pressure_error =
      std::abs(gradient + p.suspension.fluid_density * p.gravity + viscous) / viscous;
  return {error / peak, pressure_error};
}

}  // namespace

TEST(Fluid, PoiseuilleConvergesAtSecondOrder) {
  const std::vector<int> sizes = {8, 16, 32};
  std::vector<double> errors, pressure_errors;
  std::printf("plane Poiseuille from uniform inflow (W = 1 cm, Re = 0.1), row z = 3.5 W\n");
  std::printf("%6s %14s %8s %16s %8s\n", "N", "w rel error", "order", "dp/dz rel error", "order");
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const PoiseuilleErrors e = poiseuille_errors(sizes[k]);
    errors.push_back(e.velocity);
    pressure_errors.push_back(e.pressure);
    if (k == 0) {
      std::printf("%6d %14.6e %8s %16.6e %8s\n", sizes[k], errors[k], "-", pressure_errors[k], "-");
    } else {
      std::printf("%6d %14.6e %8.4f %16.6e %8.4f\n", sizes[k], errors[k],
                  std::log2(errors[k - 1] / errors[k]), pressure_errors[k],
                  std::log2(pressure_errors[k - 1] / pressure_errors[k]));
    }
  }
  // Second order: the cell-centred wall (mirrored ghost) and the five-point Laplacian are
  // O(dx²); the undeveloped remainder at z = 3.5 W (exp(−4.21 z/W) ≈ 4e-7, Stokes
  // eigenvalue of the channel) and the transient (exp(−π² ν t/W²) ≈ 4e-7) are far below the
  // finest error, so the observed order is the scheme's within ±0.15.
  for (std::size_t k = 1; k < sizes.size(); ++k)
    EXPECT_NEAR(std::log2(errors[k - 1] / errors[k]), 2.0, 0.15) << "N = " << sizes[k];
  EXPECT_LT(errors.back(), 5e-3);
  // The viscous pressure gradient −12 μU/W² of the developed flow: O(dx²) like the velocity
  // (the wall shear is O(dx²) with the mirrored ghost); 1 % at N = 32.
  EXPECT_LT(pressure_errors.back(), 1e-2);
}

TEST(Fluid, UniformColumnStaysSteadyAndDivergenceFree) {
  vd::FluidParameters p = seed_grid();
  p.side_walls = vd::SideWallCondition::free_slip;
  const double eps = 0.6;
  vd::FluidSolver fluid(p, uniform(p, eps));
  for (int k = 0; k < 200; ++k) fluid.step();
  const double interstitial = p.superficial_velocity / eps;
  const double w_error = (fluid.z_velocity().array() - interstitial).abs().maxCoeff();
  const double u_error = fluid.x_velocity().cwiseAbs().maxCoeff();
  // Hydrostatic: ε∇p = ρ_f ε g, p = 0 on the outlet face, so p = ρ_f g (H − z) at centres.
  const double height = p.cells_z * p.cell_height;
  double p_error = 0.0;
  for (int j = 0; j < p.cells_z; ++j)
    for (int i = 0; i < p.cells_x; ++i) {
      const double exact =
          p.suspension.fluid_density * p.gravity * (height - (j + 0.5) * p.cell_height);
      p_error = std::max(p_error, std::abs(fluid.pressure()[fluid.cell_index(i, j)] - exact));
    }
  std::printf(
      "uniform column: |w - U/eps| = %.3e m/s, |u| = %.3e m/s, |p - rho g (H-z)| = %.3e Pa, "
      "max |div(eps u)| = %.3e 1/s\n",
      w_error, u_error, p_error, fluid.mass_residual());
  // Round-off bounds: velocities 0.05 m/s and 200 steps of double arithmetic give ~1e-15
  // per step; 1e-12 m/s is a thousand times that. The pressure (2 kPa, a direct solve with
  // condition ~ (nz)² ~ 1e4) is exact to ~1e-12 relative; 1e-7 Pa leaves room. The
  // divergence scale is U/dz = 12 1/s; 1e-9 1/s is 1e-10 of it.
  EXPECT_LT(w_error, 1e-12);
  EXPECT_LT(u_error, 1e-12);
  EXPECT_LT(p_error, 1e-7);
  EXPECT_LT(fluid.mass_residual(), 1e-9);
}

TEST(Fluid, MassBalanceHoldsWithNonUniformVoidage) {
  vd::FluidParameters p = seed_grid();
  // Steady, non-uniform ε: ∇·(εu) = 0 in every cell after every projection.
  {
    const Eigen::VectorXd eps = banded_voidage(p, 0.0);
    vd::FluidSolver fluid(p, eps);
    double worst = 0.0;
    for (int k = 0; k < 100; ++k) {
      fluid.step();
      worst = std::max(worst, fluid.mass_residual());
    }
    std::printf("steady non-uniform eps: max |div(eps u)| over 100 steps = %.3e 1/s\n", worst);
    // Direct solve: round-off relative to the divergence scale U/dz = 12 1/s (and the
    // projected ∂ε/∂t-free fluxes); 1e-9 1/s is 1e-10 of it.
    EXPECT_LT(worst, 1e-9);
  }
  // Travelling band, ε(t) changes every step: ∂ε/∂t + ∇·(εu) = 0 with ∂ε/∂t up to
  // 0.1 · 2π · 2 · 1.5 ≈ 1.9 1/s.
  {
    vd::FluidSolver fluid(p, banded_voidage(p, 0.0));
    const Eigen::VectorXd no_drag_x = Eigen::VectorXd::Zero(fluid.x_velocity().size());
    const Eigen::VectorXd no_drag_z = Eigen::VectorXd::Zero(fluid.z_velocity().size());
    double worst = 0.0, largest_rate = 0.0;
    for (int k = 1; k <= 100; ++k) {
      const Eigen::VectorXd previous = fluid.voidage();
      const Eigen::VectorXd next = banded_voidage(p, k * p.time_step);
      largest_rate =
          std::max(largest_rate, ((next - previous) / p.time_step).cwiseAbs().maxCoeff());
      fluid.step(next, no_drag_x, no_drag_z);
      worst = std::max(worst, fluid.mass_residual());
      EXPECT_DOUBLE_EQ(fluid.mass_residual(previous), fluid.mass_residual());
    }
    std::printf(
        "travelling eps band (|d eps/dt| up to %.2f 1/s): max |d eps/dt + div(eps u)| = "
        "%.3e 1/s\n",
        largest_rate, worst);
    EXPECT_GT(largest_rate, 1.0);  // the test does exercise ∂ε/∂t
    EXPECT_LT(worst, 1e-9);        // as above: 1e-10 of U/dz
  }
}

TEST(Fluid, PoissonPatternAnalysedOnceAndReused) {
  vd::FluidParameters p = seed_grid();
  vd::FluidSolver fixed(p, banded_voidage(p, 0.0));
  for (int k = 0; k < 50; ++k) fixed.step();
  EXPECT_EQ(fixed.poisson_statistics().symbolic_analyses, 1);
  EXPECT_EQ(fixed.poisson_statistics().numeric_factorisations, 1);  // ε never changed
  EXPECT_EQ(fixed.poisson_statistics().solves, 50);

  vd::FluidSolver moving(p, banded_voidage(p, 0.0));
  const Eigen::VectorXd zx = Eigen::VectorXd::Zero(moving.x_velocity().size());
  const Eigen::VectorXd zz = Eigen::VectorXd::Zero(moving.z_velocity().size());
  for (int k = 1; k <= 50; ++k) moving.step(banded_voidage(p, k * p.time_step), zx, zz);
  EXPECT_EQ(moving.poisson_statistics().symbolic_analyses, 1);
  EXPECT_EQ(moving.poisson_statistics().numeric_factorisations, 51);  // construction + 50
  EXPECT_EQ(moving.poisson_statistics().solves, 50);
}

TEST(Fluid, DragSourceBalancesItsPressureGradientInAUniformColumn) {
  // A uniform source F_z = -f on every interior z-face (the reaction of an upward drag on
  // the particles). With ε uniform the plug flow is unchanged and the z-momentum balance
  // 0 = -ε ∂p/∂z - ρ_f ε g - F_z gives ∂p/∂z = -ρ_f g + f/ε.
  vd::FluidParameters p = seed_grid();
  p.side_walls = vd::SideWallCondition::free_slip;
  const double eps = 0.5, f = 3000.0;  // f [N/m³]: of the order of the seed bed's ε Δρ g φ
  vd::FluidSolver fluid(p, uniform(p, eps));
  const Eigen::VectorXd zx = Eigen::VectorXd::Zero(fluid.x_velocity().size());
  const Eigen::VectorXd fz = Eigen::VectorXd::Constant(fluid.z_velocity().size(), -f);
  for (int k = 0; k < 20; ++k) fluid.step(uniform(p, eps), zx, fz);
  const double gradient =
      (fluid.pressure()[fluid.cell_index(0, 41)] - fluid.pressure()[fluid.cell_index(0, 40)]) /
      p.cell_height;
  const double expected = -p.suspension.fluid_density * p.gravity + f / eps;
  // Exact in the discrete equations; 1e-9 relative covers the round-off of the direct solve.
  EXPECT_NEAR(gradient, expected, 1e-9 * std::abs(expected));
  EXPECT_LT((fluid.z_velocity().array() - p.superficial_velocity / eps).abs().maxCoeff(), 1e-12);
}

// The velocity the coupling takes the drag at (the predicted u*, drag_velocity_z) against
// the projected one, in the same steady column with its drag source: with the incremental
// projection (the default) the predictor carries the old pressure gradient, so u* = u^{n+1}
// once the pressure is steady (to round-off); Chorin's non-incremental predictor lacks the
// pressure gradient for a whole step, u* = u^{n+1} + dt (∂p/∂z)/ρ_f = u^{n+1} − dt (g − f/(ρ_f ε))
// (dem/fluid.hpp), which biased the drag of the CFD-DEM beds.
TEST(Fluid, IncrementalProjectionTakesTheDragAtTheNewVelocity) {
  for (bool incremental : {true, false}) {
    vd::FluidParameters p = seed_grid();
    p.side_walls = vd::SideWallCondition::free_slip;
    p.incremental_projection = incremental;
    const double eps = 0.5, f = 3000.0;
    vd::FluidSolver fluid(p, uniform(p, eps));
    const Eigen::VectorXd zx = Eigen::VectorXd::Zero(fluid.x_velocity().size());
    const Eigen::VectorXd fz = Eigen::VectorXd::Constant(fluid.z_velocity().size(), -f);
    for (int k = 0; k < 20; ++k) fluid.step(uniform(p, eps), zx, fz);
    const int face = fluid.z_face_index(3, 40);
    const double lag = fluid.z_velocity()[face] - fluid.drag_velocity_z()[face];
    if (incremental) {
      EXPECT_LT(std::abs(lag), 1e-12);
    } else {
      const double expected = p.time_step * (p.gravity - f / (p.suspension.fluid_density * eps));
      EXPECT_NEAR(lag, expected, 1e-9 * expected);
    }
  }
}

TEST(Fluid, BadParametersNameFieldValueAndRule) {
  const Eigen::VectorXd eps = uniform(seed_grid(), 0.6);
  {
    vd::FluidParameters p = seed_grid();
    p.cell_width = -1e-3;
    const std::string m = message_of([&] { vd::FluidSolver(p, eps); });
    EXPECT_NE(m.find("cell_width = -0.001"), std::string::npos) << m;
    EXPECT_NE(m.find("positive"), std::string::npos) << m;
  }
  {
    vd::FluidParameters p = seed_grid();
    p.cells_z = 0;
    const std::string m = message_of([&] { vd::FluidSolver(p, eps); });
    EXPECT_NE(m.find("cells_z = 0"), std::string::npos) << m;
  }
  {
    vd::FluidParameters p = seed_grid();
    p.suspension.fluid_viscosity = 1.0;  // ν = 1e-3: viscous bound 1.56e-3 s
    p.time_step = 2e-3;
    const std::string m = message_of([&] { vd::FluidSolver(p, eps); });
    EXPECT_NE(m.find("time_step = 0.002"), std::string::npos) << m;
    EXPECT_NE(m.find("viscous stability bound"), std::string::npos) << m;
    EXPECT_NE(m.find("0.0015625"), std::string::npos) << m;
  }
  {
    vd::FluidParameters p = seed_grid();  // water, U = 0.03: 1/(0.64 + 24) 1/s = 0.041 s
    p.time_step = 0.05;
    const std::string m = message_of([&] { vd::FluidSolver(p, eps); });
    EXPECT_NE(m.find("advective stability bound"), std::string::npos) << m;
  }
  {
    vd::FluidParameters p = seed_grid();
    Eigen::VectorXd bad = eps;
    bad[17] = 1.2;
    const std::string m = message_of([&] { vd::FluidSolver(p, bad); });
    EXPECT_NE(m.find("initial_voidage[17]"), std::string::npos) << m;
    EXPECT_NE(m.find("(0, 1]"), std::string::npos) << m;
    const std::string size = message_of([&] { vd::FluidSolver(p, Eigen::VectorXd::Ones(3)); });
    EXPECT_NE(size.find("640 cells"), std::string::npos) << size;
  }
}

TEST(Fluid, VelocityBeyondTheAdvectiveBoundStopsTheStep) {
  // Water, U = 0.03 m/s, 2.5 mm cells: dt = 0.03 s passes the construction check
  // 1/(2ν(2/dx²) + U(2/dx)) = 0.041 s, but at ε = 0.3 the interstitial w = 0.1 m/s needs
  // dt ≤ 1/(2ν(2/dx²) + w/dz) = 0.0246 s.
  vd::FluidParameters p = seed_grid();
  p.time_step = 0.03;
  vd::FluidSolver fluid(p, uniform(p, 0.3));
  std::string message;
  try {
    fluid.step();
  } catch (const voidwave::NumericalError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("advective bound"), std::string::npos) << message;
  EXPECT_NE(message.find("reduce the fluid time step"), std::string::npos) << message;
  EXPECT_NE(message.find("z-face"), std::string::npos) << message;
  EXPECT_EQ(fluid.steps(), 0);
}

TEST(Fluid, StepCostOnTheSeedGrid) {
  // Seed channel 2 cm × 20 cm, cells 2.5 d (d = 1 mm): 8 × 80, dt = 1e-4 s.
  vd::FluidParameters p = seed_grid();
  vd::FluidSolver fluid(p, banded_voidage(p, 0.0));
  const Eigen::VectorXd zx = Eigen::VectorXd::Zero(fluid.x_velocity().size());
  const Eigen::VectorXd zz = Eigen::VectorXd::Zero(fluid.z_velocity().size());
  std::vector<Eigen::VectorXd> fields;
  const int steps = 500;
  for (int k = 1; k <= steps; ++k) fields.push_back(banded_voidage(p, k * p.time_step));
  auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) fluid.step(fields[k], zx, zz);
  const double moving =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  start = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) fluid.step();
  const double fixed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "seed grid 8 x 80: %.1f us/step with eps changing (refactorisation), %.1f us/step "
      "with eps fixed\n",
      1e6 * moving / steps, 1e6 * fixed / steps);
  EXPECT_LT(fluid.mass_residual(), 1e-9);  // the timed steps are still correct
}
