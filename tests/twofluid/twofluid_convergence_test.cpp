// Observed order of accuracy of the 1D two-fluid model (deal.II style: a convergence table
// against a manufactured solution). Periodic column of length L; exact fields
//   phi_e = phi0 + a cos(kx - wt),   v_e = b sin(kx - wt),
// forced by the sources S_phi = d_t phi_e + d_x(phi_e v_e) (cell averages by 3-point
// Gauss quadrature, exact to O(h^6)) and S_v = d_t v_e - momentum_rate(exact face state)
// with phi_t = -d_x(phi_e v_e), the definition the discrete momentum equation uses.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>

#include "voidwave/twofluid/column.hpp"
#include "voidwave/twofluid/integrator.hpp"

namespace voidwave {
namespace {

constexpr double kL = 0.05, kPhi0 = 0.43, kA = 0.02, kB = 2e-3, kW = 3.0;
const double kK = 2.0 * std::numbers::pi / kL;

struct Exact {
  double phi, phi_x, phi_xx, phi_t, v, v_x, v_xx, v_t;
};
Exact exact(double x, double t) {
  const double th = kK * x - kW * t, c = std::cos(th), s = std::sin(th);
  return {kPhi0 + kA * c, -kA * kK * s, -kA * kK * kK * c, kA * kW * s,
          kB * s,         kB * kK * c,  -kB * kK * kK * s, -kB * kW * c};
}

twofluid::ManufacturedSource source_for(const twofluid::TwoFluidColumn& col) {
  return [&col](double t, double* sp, double* sv) {
    const twofluid::ColumnParameters& p = col.parameters();
    const double h = col.cell_width();
    const double gx[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)},
                 gw[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
    const twofluid::Drive<double> d = p.drive(t);
    for (int i = 0; i < col.cells(); ++i) {
      double avg = 0.0;
      for (int q = 0; q < 3; ++q) {
        const Exact e = exact(col.cell_centre(i) + 0.5 * h * gx[q], t);
        avg += 0.5 * gw[q] * (e.phi_t + e.phi_x * e.v + e.phi * e.v_x);
      }
      sp[i] = avg;
      const Exact e = exact(col.face(i), t);
      twofluid::FaceState<double> f;
      f.phi = f.phi_drag = e.phi;
      f.phi_z = e.phi_x;
      f.v = e.v, f.v_z = e.v_x, f.v_zz = e.v_xx;
      const double eps = 1.0 - e.phi, flux = d.flux - e.phi * e.v;
      f.u = flux / eps;
      f.u_z = (-(e.phi_x * e.v + e.phi * e.v_x) * eps + flux * e.phi_x) / (eps * eps);
      f.phi_t = -(e.phi_x * e.v + e.phi * e.v_x);
      sv[i] = e.v_t - twofluid::momentum_rate(p.suspension, p.closures, d, f,
                                              twofluid::RhsPart::all, p.dilute_floor);
    }
  };
}

// Relative L2 error of phi (cell averages) and v (faces) at t_end.
std::pair<double, double> mms_error(twofluid::Scheme scheme, int n) {
  twofluid::ColumnParameters p;
  p.boundary = twofluid::Boundary::periodic;
  p.scheme = scheme;
  p.length = kL;
  p.cells = n;
  twofluid::TwoFluidColumn col(p);
  col.set_source(source_for(col));
  const double h = col.cell_width();
  std::vector<double> y(col.size());
  auto exact_state = [&](double t, std::vector<double>& out) {
    for (int i = 0; i < n; ++i) {
      const double a = i * h, b = (i + 1) * h, th = -kW * t;  // exact cell average of phi
      out[2 * i] = kPhi0 + kA * (std::sin(kK * b + th) - std::sin(kK * a + th)) / (kK * h);
      out[2 * i + 1] = exact(col.face(i), t).v;
    }
  };
  exact_state(0.0, y);
  twofluid::IntegratorOptions o;
  o.relative_tolerance = 1e-11;
  o.absolute_tolerance = 1e-14;
  twofluid::ColumnIntegrator in(col, y, 0.0, o);
  const double t_end = 0.5;
  in.advance_to(t_end);
  std::vector<double> ye(col.size());
  exact_state(t_end, ye);
  double ep = 0, np = 0, ev = 0, nv = 0;
  for (int i = 0; i < n; ++i) {
    ep += std::pow(in.state()[2 * i] - ye[2 * i], 2), np += std::pow(ye[2 * i] - kPhi0, 2);
    ev += std::pow(in.state()[2 * i + 1] - ye[2 * i + 1], 2), nv += std::pow(ye[2 * i + 1], 2);
  }
  return {std::sqrt(ep / np), std::sqrt(ev / nv)};
}

void expect_order(twofluid::Scheme scheme, double expected, double slack) {
  std::cout << "| " << to_string(scheme) << " | N | err phi | order | err v | order |\n";
  double prev_p = 0, prev_v = 0;
  for (int n : {16, 32, 64, 128}) {
    const auto [ep, ev] = mms_error(scheme, n);
    const double op = prev_p > 0 ? std::log2(prev_p / ep) : 0,
                 ov = prev_v > 0 ? std::log2(prev_v / ev) : 0;
    std::cout << "| | " << n << " | " << ep << " | " << op << " | " << ev << " | " << ov << " |\n";
    if (n >= 64) {  // asymptotic range
      EXPECT_GT(op, expected - slack) << to_string(scheme) << " phi, N = " << n;
      EXPECT_GT(ov, expected - slack) << to_string(scheme) << " v, N = " << n;
    }
    prev_p = ep, prev_v = ev;
  }
}

// Observed in the asymptotic range (N = 64, 128): 2.00 (central2), 4.00 (central4), 2.01
// (muscl: the limiters are inactive on this smooth field, van Leer's clipping at the two
// extrema costs nothing visible in L2). Slack 0.2-0.3 for pre-asymptotic terms.
TEST(TwoFluidConvergence, Central2IsSecondOrderInSpace) {
  expect_order(twofluid::Scheme::central2, 2.0, 0.2);
}
TEST(TwoFluidConvergence, Central4IsFourthOrderInSpace) {
  expect_order(twofluid::Scheme::central4, 4.0, 0.3);
}
TEST(TwoFluidConvergence, MusclIsSecondOrderInSpace) {
  expect_order(twofluid::Scheme::muscl, 2.0, 0.2);
}

TEST(TwoFluidConvergence, ArkodeImexFixedStepOrderInTime) {
  // Same grid (central4, 64 cells, the anchor's case with a 0.02 cosine), fixed steps of
  // ARKStep's 4th-order IMEX table against a CVODE solution at rtol 1e-12: the time error
  // alone. The explicit (transport) part needs dt below ~h/c = 8 ms.
  twofluid::ColumnParameters p;
  p.boundary = twofluid::Boundary::periodic;
  p.scheme = twofluid::Scheme::central4;
  p.length = kL;
  p.cells = 64;
  const twofluid::TwoFluidColumn col(p);
  const double phi0 =
      twofluid::uniform_solid_fraction(p.suspension, p.closures, p.superficial_velocity);
  const std::vector<double> y0 = col.cosine_state(phi0, 0.02, 1);
  const double t_end = 0.4;
  twofluid::IntegratorOptions ref_o;
  ref_o.relative_tolerance = 1e-12;
  ref_o.absolute_tolerance = 1e-15;
  twofluid::ColumnIntegrator ref(col, y0, 0.0, ref_o);
  ref.advance_to(t_end);
  double prev = 0;
  std::cout << "| dt | err phi | order |\n";
  for (int steps : {100, 200, 400}) {
    twofluid::IntegratorOptions o;
    o.method = twofluid::TimeMethod::arkode_imex;
    o.fixed_step = t_end / steps;
    o.arkode_order = 4;
    twofluid::ColumnIntegrator in(col, y0, 0.0, o);
    in.advance_to(t_end);
    double e = 0, nrm = 0;
    for (int i = 0; i < col.cells(); ++i)
      e += std::pow(in.state()[2 * i] - ref.state()[2 * i], 2),
          nrm += std::pow(ref.state()[2 * i] - phi0, 2);
    e = std::sqrt(e / nrm);
    const double order = prev > 0 ? std::log2(prev / e) : 0;
    std::cout << "| " << t_end / steps << " | " << e << " | " << order << " |\n";
    if (prev > 0) {
      EXPECT_GT(order, 3.5) << "steps = " << steps;
    }
    prev = e;
  }
}

}  // namespace
}  // namespace voidwave
