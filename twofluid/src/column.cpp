#include "voidwave/twofluid/column.hpp"

#include <algorithm>
#include <set>
#include <sstream>

#include "voidwave/common/enum_names.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/scene.hpp"

namespace voidwave::twofluid {
namespace {
constexpr int kMaxColours = 32;
using JacobianJet = ceres::Jet<double, kMaxColours>;
}  // namespace

namespace {
constexpr EnumNames<Scheme, 3> kSchemeNames{
    {{Scheme::muscl, "muscl"}, {Scheme::central2, "central2"}, {Scheme::central4, "central4"}}};
}  // namespace

Scheme scheme_from_name(std::string_view name) {
  if (const auto s = value_of(kSchemeNames, name)) return *s;
  throw InputError("unknown scheme '" + std::string(name) + "'");
}

std::string_view to_string(Scheme s) { return name_of(kSchemeNames, s); }

std::vector<int> band_colouring(int cells, int conflict_distance, bool periodic) {
  const int n = cells, span = conflict_distance + 1;  // any `span` consecutive cells conflict
  std::vector<int> colour(n);
  if (!periodic || n <= 2 * conflict_distance + 1) {
    // Open band: i mod span. A periodic ring this short is a complete graph (every
    // circular distance is <= conflict_distance): one colour per cell.
    const int c = periodic ? n : span;
    for (int i = 0; i < n; ++i) colour[i] = i % c;
    return colour;
  }
  // Ring: q = floor(n/span) blocks of lengths floor(n/q) or ceil(n/q), each >= span, each
  // coloured 0, 1, 2, ... from its start. A window of `span` cells with k cells in the tail
  // of a block of length L (colours L-k ... L-1) and span-k in the head of the next
  // (colours 0 ... span-k-1) has distinct colours since L >= span: ceil(n/q) colours, the
  // chromatic number of the ring's power graph (span + ceil((n mod span)/q), Prowse &
  // Woodall 2003); below 1.5 span for q >= 2 and tending to span as n grows. (A greedy
  // colouring in cell order closes the ring badly: 512 cells of central4 needed > 16.)
  const int q = n / span;
  const int longer = n % q;  // blocks of length n/q + 1 first, then n/q
  int i = 0;
  for (int b = 0; b < q; ++b) {
    const int length = n / q + (b < longer ? 1 : 0);
    for (int k = 0; k < length; ++k) colour[i++] = k;
  }
  return colour;
}

TwoFluidColumn::TwoFluidColumn(ColumnParameters p) : p_(std::move(p)) {
  const int n = p_.cells;
  if (n < 8)
    throw InputError("twofluid.cells = " + std::to_string(n) +
                     " is out of range: allowed [8, 1000000]");
  h_ = p_.length / n;
  radius_ = p_.scheme == Scheme::central4 ? 4 : 3;
  const bool periodic = p_.boundary == Boundary::periodic;
  // Two cells whose Jacobian columns share a row (distance <= 2 radius) get different
  // colours; phi and v of one cell get colours 2c and 2c + 1.
  const std::vector<int> cell_colour = band_colouring(n, 2 * radius_, periodic);
  colours_ = 2 * (*std::max_element(cell_colour.begin(), cell_colour.end()) + 1);
  colour_.resize(2 * n);
  for (int i = 0; i < n; ++i)
    colour_[2 * i] = 2 * cell_colour[i], colour_[2 * i + 1] = 2 * cell_colour[i] + 1;
  // Sparsity: unknowns of cell c reach the rows of cells within the stencil radius.
  col_ptr_.assign(1, 0);
  for (int q = 0; q < 2 * n; ++q) {
    const int c = q / 2;
    std::set<int> rows;
    for (int o = -radius_; o <= radius_; ++o) {
      int i = c + o;
      if (periodic)
        i = detail::wrap(i, n);
      else if (i < 0 || i >= n)
        continue;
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
  const Drive<double> d = p_.drive(t);
  const Drive<JacobianJet> dj{JacobianJet(d.flux), JacobianJet(d.flux_rate),
                              JacobianJet(d.gravity)};
  // One pass per kMaxColours colours: one pass on every grid but the shortest periodic
  // rings (central4 on 17 cells: 34 colours, a complete graph).
  for (int first = 0; first < colours_; first += kMaxColours) {
    for (int q = 0; q < m; ++q) {
      yj[q] = JacobianJet(y[q]);
      if (const int c = colour_[q] - first; c >= 0 && c < kMaxColours) yj[q].v[c] = 1.0;
    }
    const int rc = rhs(dj, yj.data(), fj.data(), part);
    if (rc != 0) return rc;
    for (int q = 0; q < m; ++q) {
      const int c = colour_[q] - first;
      if (c < 0 || c >= kMaxColours) continue;
      for (int k = col_ptr_[q]; k < col_ptr_[q + 1]; ++k) values[k] = fj[row_idx_[k]].v[c];
    }
  }
  return 0;
}

namespace {
// The directional derivatives J s[i], i < W, of column.rhs at (d, y): one pass with jets of
// width W whose component i is s[i].
template <int W>
int directional_pass(const TwoFluidColumn& column, const Drive<double>& d, const double* y,
                     const double* const* s, double* const* out, RhsPart part) {
  using Jet = ceres::Jet<double, W>;
  const int m = column.size();
  std::vector<Jet> yj(m), fj(m);
  for (int q = 0; q < m; ++q) {
    yj[q] = Jet(y[q]);
    for (int i = 0; i < W; ++i) yj[q].v[i] = s[i][q];
  }
  const int rc = column.rhs(Drive<Jet>{Jet(d.flux), Jet(d.flux_rate), Jet(d.gravity)}, yj.data(),
                            fj.data(), part);
  if (rc != 0) return rc;
  for (int q = 0; q < m; ++q)
    for (int i = 0; i < W; ++i) out[i][q] = fj[q].v[i];
  return 0;
}
}  // namespace

int TwoFluidColumn::jacobian_times(double t, const double* y, int n, const double* const* s,
                                   double* const* out, RhsPart part) const {
  const Drive<double> d = p_.drive(t);
  for (int first = 0; first < n; first += 4) {
    const double* const* si = s + first;
    double* const* oi = out + first;
    int rc = 0;
    switch (std::min(n - first, 4)) {
      case 1:
        rc = directional_pass<1>(*this, d, y, si, oi, part);
        break;
      case 2:
        rc = directional_pass<2>(*this, d, y, si, oi, part);
        break;
      case 3:
        rc = directional_pass<3>(*this, d, y, si, oi, part);
        break;
      default:
        rc = directional_pass<4>(*this, d, y, si, oi, part);
        break;
    }
    if (rc != 0) return rc;
  }
  return 0;
}

std::array<std::vector<double>, 3> TwoFluidColumn::drive_derivatives(double t,
                                                                     const double* y) const {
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

}  // namespace voidwave::twofluid
