#pragma once
// One reusable check for every closure: the ceres::Jet derivative of a templated function
// against a central finite difference. Central differences with h = 1e-5 max(|x|, 1e-3)
// have truncation error ~ h^2 |f'''|/6 and round-off ~ 1e-16 |f|/h, both below 1e-8
// relative for the smooth closures here; 1e-6 leaves a margin of 100.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace voidwave::testing {

template <class F>
void expect_jet_derivative_matches_finite_difference(const F& f, double x, double rel_tol = 1e-6) {
  const ceres::Jet<double, 1> j = f(ceres::Jet<double, 1>(x, 0));
  const double h = 1e-5 * std::max(std::abs(x), 1e-3);
  const double fd = (f(x + h) - f(x - h)) / (2.0 * h);
  EXPECT_NEAR(j.a, f(x), 1e-14 * std::abs(f(x))) << "value at x = " << x;
  EXPECT_NEAR(j.v[0], fd, rel_tol * std::max(std::abs(fd), 1e-12)) << "derivative at x = " << x;
}

}  // namespace voidwave::testing
