#include "voidwave/twofluid/column.hpp"

#include <algorithm>
#include <set>
#include <sstream>

#include "voidwave/common/error.hpp"
#include "voidwave/common/scene.hpp"

namespace voidwave {
namespace {
constexpr int kMaxColours = 32;
using JacobianJet = ceres::Jet<double, kMaxColours>;
}  // namespace

Scheme scheme_from_name(std::string_view name) {
  if (name == "muscl") return Scheme::muscl;
  if (name == "central2") return Scheme::central2;
  if (name == "central4") return Scheme::central4;
  throw InputError("unknown scheme '" + std::string(name) + "'");
}

std::string_view to_string(Scheme s) {
  switch (s) {
    case Scheme::muscl: return "muscl";
    case Scheme::central2: return "central2";
    case Scheme::central4: return "central4";
  }
  return "?";
}

TwoFluidColumn::TwoFluidColumn(ColumnParameters p) : p_(std::move(p)) {
  const int n = p_.cells;
  if (n < 8) throw InputError("twofluid.cells = " + std::to_string(n) + " is out of range: allowed [8, 1000000]");
  h_ = p_.length / n;
  radius_ = p_.scheme == Scheme::central4 ? 4 : 3;
  const bool periodic = p_.boundary == Boundary::periodic;
  auto distance = [&](int i, int j) {
    const int d = std::abs(i - j);
    return periodic ? std::min(d, n - d) : d;
  };
  // Greedy colouring of cells: two cells whose Jacobian columns share a row (distance
  // <= 2 radius) get different colours.
  std::vector<int> cell_colour(n, -1);
  int max_colour = 0;
  for (int i = 0; i < n; ++i) {
    std::vector<bool> used(2 * radius_ + 2 + 2 * radius_, false);
    for (int j = 0; j < n; ++j)
      if (cell_colour[j] >= 0 && distance(i, j) <= 2 * radius_) used[cell_colour[j]] = true;
    int c = 0;
    while (used[c]) ++c;
    cell_colour[i] = c;
    max_colour = std::max(max_colour, c);
  }
  colours_ = 2 * (max_colour + 1);
  if (colours_ > kMaxColours)
    throw std::logic_error("TwoFluidColumn: Jacobian colouring needs more than 32 colours");
  colour_.resize(2 * n);
  for (int i = 0; i < n; ++i) colour_[2 * i] = 2 * cell_colour[i], colour_[2 * i + 1] = 2 * cell_colour[i] + 1;
  // Sparsity: unknowns of cell c reach the rows of cells within the stencil radius.
  col_ptr_.assign(1, 0);
  for (int q = 0; q < 2 * n; ++q) {
    const int c = q / 2;
    std::set<int> rows;
    for (int o = -radius_; o <= radius_; ++o) {
      int i = c + o;
      if (periodic) i = detail::wrap(i, n);
      else if (i < 0 || i >= n) continue;
      rows.insert(2 * i);
      rows.insert(2 * i + 1);
    }
    row_idx_.insert(row_idx_.end(), rows.begin(), rows.end());
    col_ptr_.push_back(static_cast<int>(row_idx_.size()));
  }
}

int TwoFluidColumn::rhs(double t, const double* y, double* ydot, RhsPart part) const {
  const int rc = rhs(p_.drive(t), y, ydot, part);
  if (rc == 0 && source_) {
    std::vector<double> sp(p_.cells), sv(p_.cells);
    source_(t, sp.data(), sv.data());
    for (int i = 0; i < p_.cells; ++i) {
      if (part != RhsPart::relaxation) ydot[2 * i] += sp[i];
      if (part != RhsPart::relaxation && !(p_.boundary == Boundary::piston && i == p_.cells - 1))
        ydot[2 * i + 1] += sv[i];
    }
  }
  return rc;
}

int TwoFluidColumn::jacobian(double t, const double* y, double* values, RhsPart part) const {
  const int m = size();
  std::vector<JacobianJet> yj(m), fj(m);
  for (int q = 0; q < m; ++q) {
    yj[q] = JacobianJet(y[q]);
    yj[q].v[colour_[q]] = 1.0;
  }
  const Drive<double> d = p_.drive(t);
  const Drive<JacobianJet> dj{JacobianJet(d.flux), JacobianJet(d.flux_rate), JacobianJet(d.gravity)};
  const int rc = rhs(dj, yj.data(), fj.data(), part);
  if (rc != 0) return rc;
  for (int q = 0; q < m; ++q)
    for (int k = col_ptr_[q]; k < col_ptr_[q + 1]; ++k) values[k] = fj[row_idx_[k]].v[colour_[q]];
  return 0;
}

std::array<std::vector<double>, 3> TwoFluidColumn::drive_derivatives(double t, const double* y) const {
  using J3 = ceres::Jet<double, 3>;
  const int m = size();
  std::vector<J3> yj(y, y + m), fj(m);
  const Drive<double> d = p_.drive(t);
  const Drive<J3> dj{J3(d.flux, 0), J3(d.flux_rate, 1), J3(d.gravity, 2)};
  if (rhs(dj, yj.data(), fj.data(), RhsPart::all) != 0)
    throw NumericalError("drive_derivatives: unphysical state");
  std::array<std::vector<double>, 3> out;
  for (int k = 0; k < 3; ++k) {
    out[k].resize(m);
    for (int q = 0; q < m; ++q) out[k][q] = fj[q].v[k];
  }
  return out;
}

double TwoFluidColumn::particle_volume(const double* y) const {
  double sum = 0.0;
  for (int i = 0; i < p_.cells; ++i) sum += y[2 * i];
  return sum * h_;
}

std::vector<double> TwoFluidColumn::cosine_state(double phi0, double amp, int mode) const {
  std::vector<double> y(size(), 0.0);
  const double k = 2.0 * std::numbers::pi * mode / p_.length;
  for (int i = 0; i < p_.cells; ++i) {
    const double a = i * h_, b = (i + 1) * h_;
    y[2 * i] = phi0 + (mode == 0 ? amp : amp * (std::sin(k * b) - std::sin(k * a)) / (k * h_));
  }
  return y;
}

std::vector<double> TwoFluidColumn::bed_state(double phi0, double solid_height) const {
  std::vector<double> y(size(), 0.0);
  const double top = solid_height / phi0;
  for (int i = 0; i < p_.cells; ++i) {
    const double a = i * h_, b = (i + 1) * h_;
    y[2 * i] = phi0 * std::clamp((top - a) / h_, 0.0, 1.0) * (b > a ? 1.0 : 0.0);
  }
  return y;
}

}  // namespace voidwave
