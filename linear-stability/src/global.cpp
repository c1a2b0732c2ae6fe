#include "voidwave/stability/global.hpp"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>

#include "voidwave/common/error.hpp"
#include "voidwave/twofluid/run.hpp"

namespace voidwave::stability {
namespace {
twofluid::ColumnParameters unforced(twofluid::ColumnParameters p) {
  p.piston = {};
  return p;
}
}  // namespace

GlobalAnalysis::GlobalAnalysis(const twofluid::ColumnParameters& p, double phi0,
                               double solid_height, const twofluid::IntegratorOptions& base_options)
    : column_(unforced(p)) {
  if (p.boundary != twofluid::Boundary::piston)
    throw InputError("global analysis needs twofluid.boundary = \"piston\"");
  twofluid::IntegratorOptions o = base_options;
  o.method = twofluid::TimeMethod::cvode_bdf;
  base_ = twofluid::steady_bed(column_, phi0, solid_height, o);
  // The atmosphere above the bed decays to ~1e-300: flush phi below 1e-20 to zero (nothing
  // physical is lost) so that the operator carries no subnormal numbers, which would make
  // the dense eigen-solver orders of magnitude slower.
  for (int i = 0; i < column_.cells(); ++i)
    if (std::abs(base_[2 * i]) < 1e-20) base_[2 * i] = 0.0;
  std::vector<double> r(column_.size());
  if (column_.rhs(0.0, base_.data(), r.data()) != 0)
    throw NumericalError("global analysis: unphysical base state");
  for (int i = 0; i < column_.cells(); ++i) residual_ = std::max(residual_, std::abs(r[2 * i + 1]));
  jacobian_.resize(column_.jacobian_row_indices().size());
  if (column_.jacobian(0.0, base_.data(), jacobian_.data()) != 0)
    throw NumericalError("global analysis: Jacobian at the base state failed");
}

ForcedResponse GlobalAnalysis::forced_response(double amplitude, double frequency) const {
  using C = std::complex<double>;
  const int m = column_.size();
  const double w = 2.0 * std::numbers::pi * frequency;
  const auto& cp = column_.jacobian_column_starts();
  const auto& ri = column_.jacobian_row_indices();
  std::vector<Eigen::Triplet<C>> t;
  t.reserve(jacobian_.size() + m);
  for (int q = 0; q < m; ++q) {
    for (int k = cp[q]; k < cp[q + 1]; ++k) t.emplace_back(ri[k], q, -jacobian_[k]);
    t.emplace_back(q, q, C(0.0, -w));
  }
  Eigen::SparseMatrix<C> a(m, m);
  a.setFromTriplets(t.begin(), t.end());  // duplicates (diagonal) are summed
  // Forcing, per unit A: dj = -A w Re e^{-iwt}, dj' = A w^2 Re(i e^{-iwt}),
  // dg_eff = -A w^2 Re(i e^{-iwt}) (z_b = A sin wt).
  const auto d = column_.drive_derivatives(0.0, base_.data());
  Eigen::VectorXcd b(m);
  for (int q = 0; q < m; ++q)
    b[q] = amplitude * (-w * d[0][q] + C(0.0, w * w) * d[1][q] - C(0.0, w * w) * d[2][q]);
  Eigen::SparseLU<Eigen::SparseMatrix<C>> lu;
  lu.compute(a);
  if (lu.info() != Eigen::Success)
    throw NumericalError("global forced response: factorisation failed");
  const Eigen::VectorXcd x = lu.solve(b);
  ForcedResponse r{frequency, amplitude, {}, {}};
  for (int i = 0; i < column_.cells(); ++i) {
    r.solid_fraction.push_back(x[2 * i]);
    r.particle_velocity.push_back(x[2 * i + 1]);
  }
  return r;
}

std::vector<GlobalMode> GlobalAnalysis::leading_modes(int count) const {
  // The dense eigenproblem is restricted to the bed and a margin of 4 cells above it: the
  // empty cells above (phi = 0) only carry the fall of isolated beads, and including them
  // makes the dense QR iteration an order of magnitude slower.
  const double bed_min = 1e-3;  // a cell belongs to the bed where phi_base > 1e-3
  int top = 0;
  for (int i = 0; i < column_.cells(); ++i)
    if (base_[2 * i] > bed_min) top = i;
  const int cells = std::min(column_.cells(), top + 5), m = 2 * cells;
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(m, m);
  const auto& cp = column_.jacobian_column_starts();
  const auto& ri = column_.jacobian_row_indices();
  for (int q = 0; q < m; ++q)
    for (int k = cp[q]; k < cp[q + 1]; ++k)
      if (ri[k] < m) j(ri[k], q) = jacobian_[k];
  Eigen::EigenSolver<Eigen::MatrixXd> es(j, true);
  if (es.info() != Eigen::Success) throw NumericalError("global modes: eigen-solver failed");
  std::vector<GlobalMode> modes;
  for (int k = 0; k < m; ++k) {
    const std::complex<double> lambda = es.eigenvalues()[k];
    if (std::abs(lambda) < 1e-8) continue;
    double in = 0.0, all = 0.0;
    for (int i = 0; i < cells; ++i) {
      const double e = std::norm(es.eigenvectors()(2 * i, k));
      all += e;
      if (base_[2 * i] > bed_min) in += e;
    }
    // Modes living mostly in the margin above the surface belong to the truncation, not the bed.
    if (all > 0.0 && in / all > 0.9)
      modes.push_back({std::complex<double>(0.0, 1.0) * lambda, in / all});
  }
  std::sort(modes.begin(), modes.end(), [](const GlobalMode& a, const GlobalMode& b) {
    return a.frequency.imag() > b.frequency.imag();
  });
  if (static_cast<int>(modes.size()) > count) modes.resize(count);
  return modes;
}

}  // namespace voidwave::stability
