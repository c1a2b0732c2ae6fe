// The ensemble of a wave statistic over independent members (wave_statistics.hpp):
// member-scatter errors, PHYSICS.md §6.
#include <cmath>
#include <limits>

#include "statistics_detail.hpp"
#include "voidwave/common/wave_statistics.hpp"

namespace voidwave {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using detail::standard_deviation;

}  // namespace

EnsembleEstimate combine_members(const std::vector<MemberEstimate>& members) {
  std::vector<const MemberEstimate*> ok;
  for (const auto& m : members)
    if (std::isfinite(m.value)) ok.push_back(&m);
  EnsembleEstimate e{kNaN, kNaN, kNaN, static_cast<int>(ok.size()), "member-scatter"};
  if (ok.empty()) return e;
  if (ok.size() == 1) {
    e.mean = ok.front()->value, e.error = ok.front()->error;
    e.error_method = "block-bootstrap";
    return e;
  }
  std::vector<double> v;
  double sum = 0.0;
  for (const auto* m : ok) v.push_back(m->value), sum += m->value;
  e.mean = sum / static_cast<double>(v.size());
  e.scatter = standard_deviation(v);
  e.error = e.scatter / std::sqrt(static_cast<double>(v.size()));
  return e;
}

EnsembleProfile combine_profiles(const std::vector<MemberProfile>& members) {
  EnsembleProfile e;
  e.members = static_cast<int>(members.size());
  e.error_method = members.size() > 1 ? "member-scatter" : "block-bootstrap";
  if (members.empty()) return e;
  const MemberProfile& first = members.front();
  for (std::size_t i = 0; i < first.height.size(); ++i) {
    const double below = i > 0 ? first.height[i] - first.height[i - 1] : kNaN;
    const double above = i + 1 < first.height.size() ? first.height[i + 1] - first.height[i] : kNaN;
    const double step =
        std::isfinite(below) ? (std::isfinite(above) ? std::min(below, above) : below) : above;
    const double tolerance = std::isfinite(step) ? 0.5 * step : 0.0;
    std::vector<std::size_t> at;
    for (const MemberProfile& m : members) {
      std::size_t best = m.height.size();
      for (std::size_t k = 0; k < m.height.size(); ++k)
        if (std::abs(m.height[k] - first.height[i]) <= tolerance &&
            (best == m.height.size() ||
             std::abs(m.height[k] - first.height[i]) < std::abs(m.height[best] - first.height[i])))
          best = k;
      if (best == m.height.size()) break;
      at.push_back(best);
    }
    if (at.size() != members.size()) continue;
    std::complex<double> x = 0.0;
    double mean = 0.0;
    for (std::size_t m = 0; m < members.size(); ++m)
      x += members[m].amplitude[at[m]], mean += members[m].mean[at[m]];
    const auto n = static_cast<double>(members.size());
    x /= n;
    double error = members.front().error[at.front()];
    if (members.size() > 1) {
      double scatter = 0.0;
      for (std::size_t m = 0; m < members.size(); ++m)
        scatter += std::norm(members[m].amplitude[at[m]] - x);
      error = std::sqrt(scatter / (2.0 * n * (n - 1.0)));
    }
    e.height.push_back(first.height[i]), e.mean.push_back(mean / n), e.amplitude.push_back(x);
    e.error.push_back(error);
  }
  return e;
}

}  // namespace voidwave
