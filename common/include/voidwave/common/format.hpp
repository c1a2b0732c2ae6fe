#pragma once
// Number formatting shared by the commands' text and JSON output.
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace voidwave {

// x with `precision` significant digits; "n/a" for NaN, "inf"/"-inf" for infinities.
inline std::string fmt(double x, int precision = 6) {
  if (std::isnan(x)) return "n/a";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s << std::setprecision(precision) << x;
  return s.str();
}

// x with `decimals` digits after the point (std::fixed).
inline std::string fixed(double x, int decimals) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << x;
  return s.str();
}

// The words of v with sep between them.
inline std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

// A JSON number, or null where the quantity is not defined (NaN, inf).
inline nlohmann::json number_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json();
}

}  // namespace voidwave
