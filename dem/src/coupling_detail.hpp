#pragma once
// What the CFD-DEM coupling's files (coupling.cpp: parameters, weights, deposition,
// checkpoints; coupling_exchange.cpp: the exchange) share. Private to the dem library.
#include <algorithm>
#include <sstream>
#include <string>

#include "voidwave/common/drag.hpp"

namespace voidwave::dem::detail {

// A number in messages: 6 significant digits.
inline std::string format(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

// Di Felice drag coefficient β = |F_d| / |u_r| [kg/s] (PHYSICS.md §3); the law is finite
// (Stokes-like) as u_r → 0, where β takes its limit.
inline double drag_coefficient(const Suspension& s, double voidage, double slip_speed) {
  const double speed = std::max(slip_speed, 1e-12);
  return DiFeliceDrag::particle_force(s, voidage, speed) / speed;
}

}  // namespace voidwave::dem::detail
