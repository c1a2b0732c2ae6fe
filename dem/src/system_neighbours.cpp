// DemSystem's neighbour list (system.hpp): a cell-sorted half list rebuilt when a particle
// has moved half the skin, carrying the tangential contact history over by particle ids,
// and the incoming lists of the force pass.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "voidwave/dem/system.hpp"

namespace voidwave::dem {
namespace {

template <class T>
void permute(std::vector<T>& v, const std::vector<std::int32_t>& order, std::vector<T>& tmp) {
  tmp.resize(v.size());
  for (std::size_t p = 0; p < order.size(); ++p) tmp[p] = v[static_cast<std::size_t>(order[p])];
  v.swap(tmp);
}

// The tangential history of a neighbour list by particle ids: for the lower id a of each
// pair with a history, entries hist_begin[a] .. hist_begin[a + 1] of (higher id, xi).
struct ContactHistory {
  std::vector<std::int32_t> hist_begin;
  std::vector<std::pair<std::int64_t, double>> hist;
};

ContactHistory contact_history(std::size_t n, const std::vector<std::int32_t>& row_begin,
                               const std::vector<std::int32_t>& partner,
                               const std::vector<double>& xi_pair,
                               const std::vector<std::int64_t>& id) {
  ContactHistory history;
  std::vector<std::int32_t>& hist_begin = history.hist_begin;
  std::vector<std::pair<std::int64_t, double>>& hist = history.hist;
  hist_begin.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (auto k = row_begin[i]; k < row_begin[i + 1]; ++k) {
      if (xi_pair[static_cast<std::size_t>(k)] == 0.0) continue;
      const auto j = static_cast<std::size_t>(partner[static_cast<std::size_t>(k)]);
      ++hist_begin[static_cast<std::size_t>(std::min(id[i], id[j])) + 1];
    }
  }
  for (std::size_t a = 0; a < n; ++a) hist_begin[a + 1] += hist_begin[a];
  hist.resize(static_cast<std::size_t>(hist_begin[n]));
  std::vector<std::int32_t> fill(hist_begin.begin(), hist_begin.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    for (auto k = row_begin[i]; k < row_begin[i + 1]; ++k) {
      const double xi = xi_pair[static_cast<std::size_t>(k)];
      if (xi == 0.0) continue;
      const auto j = static_cast<std::size_t>(partner[static_cast<std::size_t>(k)]);
      const auto lo = static_cast<std::size_t>(std::min(id[i], id[j]));
      hist[static_cast<std::size_t>(fill[lo]++)] = {std::max(id[i], id[j]), xi};
    }
  }
  return history;
}

// Each pair of the new list takes the history its particles had (zero if none).
void carry_history(const ContactHistory& history, std::size_t n,
                   const std::vector<std::int32_t>& row_begin,
                   const std::vector<std::int32_t>& partner, const std::vector<std::int64_t>& id,
                   std::vector<double>& xi_pair) {
  const std::vector<std::int32_t>& hist_begin = history.hist_begin;
  const std::vector<std::pair<std::int64_t, double>>& hist = history.hist;
  for (std::size_t i = 0; i < n; ++i) {
    for (auto k = row_begin[i]; k < row_begin[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(partner[static_cast<std::size_t>(k)]);
      const auto lo = static_cast<std::size_t>(std::min(id[i], id[j]));
      const std::int64_t hi = std::max(id[i], id[j]);
      for (auto h = hist_begin[lo]; h < hist_begin[lo + 1]; ++h) {
        if (hist[static_cast<std::size_t>(h)].first == hi) {
          xi_pair[static_cast<std::size_t>(k)] = hist[static_cast<std::size_t>(h)].second;
          break;
        }
      }
    }
  }
}

}  // namespace

void DemSystem::rebuild_neighbour_list() {
  const std::size_t n = size();
  const bool tangential =
      params_.contact.friction_coefficient > 0.0 || params_.contact.cohesion > 0.0;

  // 1. Contact history of the old list, bucketed by the lower particle id.
  ContactHistory history;
  if (tangential && !partner_.empty())
    history = contact_history(n, row_begin_, partner_, xi_pair_, id_);

  // 2. Stable counting sort by cell (z-major), then permute the particle arrays.
  const double cell_w = params_.container.width / cells_x_;
  const double cell_h = params_.container.height / cells_z_;
  const std::size_t n_cells = static_cast<std::size_t>(cells_x_) * cells_z_;
  std::vector<std::int32_t> cell(n);
  std::vector<std::int32_t> cell_begin(n_cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int cx = std::clamp(static_cast<int>(std::floor(x_[i] / cell_w)), 0, cells_x_ - 1);
    const int cz =
        std::clamp(static_cast<int>(std::floor((z_[i] - grid_z0_) / cell_h)), 0, cells_z_ - 1);
    cell[i] = cz * cells_x_ + cx;
    ++cell_begin[static_cast<std::size_t>(cell[i]) + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) cell_begin[c + 1] += cell_begin[c];
  std::vector<std::int32_t> order(n);
  {
    std::vector<std::int32_t> fill(cell_begin.begin(), cell_begin.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      order[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell[i])]++)] =
          static_cast<std::int32_t>(i);
    }
  }
  {
    std::vector<double> tmp;
    for (auto* v :
         {&x_, &z_, &vx_, &vz_, &spin_, &fx_, &fz_, &torque_, &xi_left_, &xi_right_, &xi_piston_}) {
      permute(*v, order, tmp);
    }
    if (has_external_) {
      permute(ext_fx_, order, tmp);
      permute(ext_fz_, order, tmp);
      permute(ext_inv_mass_, order, tmp);
      permute(ext_gravity_factor_, order, tmp);
    }
    std::vector<std::int64_t> tmp_id;
    permute(id_, order, tmp_id);
    std::vector<std::int32_t> tmp_cell;
    permute(cell, order, tmp_cell);
  }

  // 3. Half list: own cell (partners after i) and the four forward cells.
  const double cut = params_.particles.diameter + params_.integration.neighbour_skin;
  const double cut2 = cut * cut;
  row_begin_.assign(n + 1, 0);
  partner_.clear();
  partner_.reserve(n * 4);
  for (std::size_t i = 0; i < n; ++i) {
    const int c = cell[i];
    const int cx = c % cells_x_;
    const int cz = c / cells_x_;
    auto scan = [&](std::size_t from, std::size_t to) {
      for (std::size_t j = from; j < to; ++j) {
        const double dx = x_[j] - x_[i];
        const double dz = z_[j] - z_[i];
        if (dx * dx + dz * dz < cut2) partner_.push_back(static_cast<std::int32_t>(j));
      }
    };
    scan(i + 1, static_cast<std::size_t>(cell_begin[static_cast<std::size_t>(c) + 1]));
    const int forward[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
    for (const auto& f : forward) {
      const int nx = cx + f[0];
      const int nz = cz + f[1];
      if (nx < 0 || nx >= cells_x_ || nz >= cells_z_) continue;
      const auto nc = static_cast<std::size_t>(nz * cells_x_ + nx);
      scan(static_cast<std::size_t>(cell_begin[nc]), static_cast<std::size_t>(cell_begin[nc + 1]));
    }
    row_begin_[i + 1] = static_cast<std::int32_t>(partner_.size());
  }
  xi_pair_.assign(partner_.size(), 0.0);

  // 4. Carry the tangential history over by particle ids.
  if (!history.hist.empty()) carry_history(history, n, row_begin_, partner_, id_, xi_pair_);
  prepare_pair_buffers();
  x_ref_ = x_;
  z_ref_ = z_;
  ++rebuilds_;
}

void DemSystem::prepare_pair_buffers() {
  const std::size_t n = size(), n_pairs = partner_.size();
  for (auto* pair_buffer : {&reaction_x_, &reaction_z_, &reaction_torque_})
    pair_buffer->assign(n_pairs, 0.0);
  for (auto* row_buffer : {&row_fx_, &row_fz_, &row_torque_}) row_buffer->assign(n, 0.0);
  in_begin_.assign(n + 1, 0);
  for (const auto j : partner_) ++in_begin_[static_cast<std::size_t>(j) + 1];
  for (std::size_t j = 0; j < n; ++j) in_begin_[j + 1] += in_begin_[j];
  in_pair_.resize(partner_.size());
  std::vector<std::int32_t> fill(in_begin_.begin(), in_begin_.end() - 1);
  for (std::size_t k = 0; k < partner_.size(); ++k) {
    in_pair_[static_cast<std::size_t>(fill[static_cast<std::size_t>(partner_[k])]++)] =
        static_cast<std::int32_t>(k);
  }
}

}  // namespace voidwave::dem
