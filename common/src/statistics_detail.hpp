#pragma once
// Sample statistics shared by wave_statistics.cpp and ensemble_statistics.cpp (private).
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace voidwave::detail {

inline constexpr double kStatisticsNaN = std::numeric_limits<double>::quiet_NaN();

inline double standard_deviation(const std::vector<double>& x) {
  double m = 0.0;
  int n = 0;
  for (double v : x)
    if (std::isfinite(v)) m += v, ++n;
  if (n < 2) return kStatisticsNaN;
  m /= n;
  double s = 0.0;
  for (double v : x)
    if (std::isfinite(v)) s += (v - m) * (v - m);
  return std::sqrt(s / (n - 1));
}

// Linear interpolation between order statistics of the finite values; p in [0, 1].
inline double percentile(std::vector<double> x, double p) {
  std::erase_if(x, [](double v) { return !std::isfinite(v); });
  if (x.empty()) return kStatisticsNaN;
  std::sort(x.begin(), x.end());
  const double at = p * static_cast<double>(x.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(lo + 1, x.size() - 1);
  return x[lo] + (at - static_cast<double>(lo)) * (x[hi] - x[lo]);
}

inline double median(std::vector<double> x) { return percentile(std::move(x), 0.5); }

}  // namespace voidwave::detail
