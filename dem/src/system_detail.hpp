#pragma once
// What the parts of DemSystem (system.cpp: state, piston, external forces; system_neighbours,
// system_forces, system_diagnostics.cpp) share. Private to the dem library.
#include <cstddef>
#include <sstream>
#include <string>

namespace voidwave::dem::detail {

inline constexpr std::size_t kSlotStride = 8;  // doubles per thread slot: one cache line

// A number in messages: 6 significant digits.
inline std::string str(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace voidwave::dem::detail
