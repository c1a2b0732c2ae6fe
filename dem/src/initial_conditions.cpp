#include "voidwave/dem/initial_conditions.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "voidwave/dem/errors.hpp"

namespace voidwave::dem {
namespace {

// MT19937 with the reference init_by_array seeding that CPython's random.seed(int) uses
// (key = the 32-bit words of |seed|), and random() = (a·2^26 + b) / 2^53 with
// a = next() >> 5, b = next() >> 6 (CPython Modules/_randommodule.c).
class PythonRandom {
 public:
  explicit PythonRandom(std::uint32_t seed) {
    init_genrand(19650218u);
    const std::uint32_t key = seed;
    std::size_t i = 1, j = 0;
    for (std::size_t k = kN; k > 0; --k) {
      mt_[i] = (mt_[i] ^ ((mt_[i - 1] ^ (mt_[i - 1] >> 30)) * 1664525u)) + key +
               static_cast<std::uint32_t>(j);
      ++i;
      j = 0;  // key length 1
      if (i >= kN) {
        mt_[0] = mt_[kN - 1];
        i = 1;
      }
    }
    for (std::size_t k = kN - 1; k > 0; --k) {
      mt_[i] = (mt_[i] ^ ((mt_[i - 1] ^ (mt_[i - 1] >> 30)) * 1566083941u)) -
               static_cast<std::uint32_t>(i);
      ++i;
      if (i >= kN) {
        mt_[0] = mt_[kN - 1];
        i = 1;
      }
    }
    mt_[0] = 0x80000000u;
  }
  double random() {
    const std::uint32_t a = next() >> 5, b = next() >> 6;
    return (a * 67108864.0 + b) * (1.0 / 9007199254740992.0);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * random(); }

 private:
  static constexpr std::size_t kN = 624, kM = 397;
  void init_genrand(std::uint32_t s) {
    mt_[0] = s;
    for (std::size_t i = 1; i < kN; ++i) {
      mt_[i] = 1812433253u * (mt_[i - 1] ^ (mt_[i - 1] >> 30)) + static_cast<std::uint32_t>(i);
    }
    index_ = kN;
  }
  std::uint32_t next() {
    if (index_ >= kN) {
      for (std::size_t k = 0; k < kN; ++k) {
        const std::uint32_t y = (mt_[k] & 0x80000000u) | (mt_[(k + 1) % kN] & 0x7fffffffu);
        mt_[k] = mt_[(k + kM) % kN] ^ (y >> 1) ^ ((y & 1u) ? 0x9908b0dfu : 0u);
      }
      index_ = 0;
    }
    std::uint32_t y = mt_[index_++];
    y ^= y >> 11;
    y ^= (y << 7) & 0x9d2c5680u;
    y ^= (y << 15) & 0xefc60000u;
    y ^= y >> 18;
    return y;
  }
  std::array<std::uint32_t, kN> mt_{};
  std::size_t index_ = kN;
};

}  // namespace

ParticleSet loose_lattice(const LatticeParameters& l) {
  if (l.count <= 0) {
    throw ParameterError("lattice.count = " + std::to_string(l.count) + ": must be > 0");
  }
  if (l.columns <= 0) {
    throw ParameterError("lattice.columns = " + std::to_string(l.columns) + ": must be > 0");
  }
  if (!(l.pitch > 0.0) || !(l.jitter >= 0.0)) {
    throw ParameterError("lattice.pitch = " + std::to_string(l.pitch) + ", lattice.jitter = " +
                         std::to_string(l.jitter) + ": need pitch > 0 and jitter >= 0");
  }
  PythonRandom rng(l.seed);
  ParticleSet out;
  for (std::int64_t k = 0; k < l.count; ++k) {
    const auto i = static_cast<double>(k % l.columns), j = static_cast<double>(k / l.columns);
    const double x = l.first_x + i * l.pitch + rng.uniform(-l.jitter, l.jitter);
    out.add(x, l.first_z + j * l.pitch);
  }
  return out;
}

ParticleSet random_insertion(const RandomInsertionParameters& q) {
  if (q.count <= 0 || !(q.diameter > 0.0) || !(q.x_max >= q.x_min) || !(q.z_max >= q.z_min) ||
      !(q.gap >= 0.0) || q.max_attempts <= 0) {
    throw ParameterError("random insertion: need count > 0 (got " + std::to_string(q.count) +
                         "), diameter > 0, x_max >= x_min, z_max >= z_min, gap >= 0, "
                         "max_attempts > 0");
  }
  const double min_dist = q.diameter + q.gap;
  const double min_dist2 = min_dist * min_dist;
  const int nx = std::max(1, static_cast<int>((q.x_max - q.x_min) / min_dist));
  const int nz = std::max(1, static_cast<int>((q.z_max - q.z_min) / min_dist));
  const double cw = std::max((q.x_max - q.x_min) / nx, 1e-300);
  const double ch = std::max((q.z_max - q.z_min) / nz, 1e-300);
  std::vector<std::vector<std::int32_t>> cells(static_cast<std::size_t>(nx) * nz);
  auto cell_of = [&](double x, double z) {
    const int cx = std::clamp(static_cast<int>((x - q.x_min) / cw), 0, nx - 1);
    const int cz = std::clamp(static_cast<int>((z - q.z_min) / ch), 0, nz - 1);
    return std::pair<int, int>{cx, cz};
  };
  std::mt19937_64 rng(q.seed);
  std::uniform_real_distribution<double> ux(q.x_min, q.x_max), uz(q.z_min, q.z_max);
  ParticleSet out;
  std::int64_t attempts = 0;
  while (static_cast<std::int64_t>(out.size()) < q.count) {
    if (++attempts > q.max_attempts) {
      throw ParameterError("random insertion: placed only " + std::to_string(out.size()) + " of " +
                           std::to_string(q.count) + " particles in " +
                           std::to_string(q.max_attempts) +
                           " attempts; enlarge the region or insert fewer");
    }
    const double x = ux(rng), z = uz(rng);
    const auto [cx, cz] = cell_of(x, z);
    bool free = true;
    for (int dz = -1; dz <= 1 && free; ++dz) {
      for (int dx = -1; dx <= 1 && free; ++dx) {
        const int ax = cx + dx, az = cz + dz;
        if (ax < 0 || ax >= nx || az < 0 || az >= nz) continue;
        for (const auto k : cells[static_cast<std::size_t>(az * nx + ax)]) {
          const double ex = out.x[static_cast<std::size_t>(k)] - x;
          const double ez = out.z[static_cast<std::size_t>(k)] - z;
          if (ex * ex + ez * ez < min_dist2) {
            free = false;
            break;
          }
        }
      }
    }
    if (!free) continue;
    cells[static_cast<std::size_t>(cz * nx + cx)].push_back(static_cast<std::int32_t>(out.size()));
    out.add(x, z);
  }
  return out;
}

ParticleSet read_lammps_data(const std::filesystem::path& file,
                             const ParticleProperties& particles) {
  std::ifstream in(file);
  if (!in) throw ParameterError("cannot open LAMMPS data file " + file.string());
  std::string line;
  std::int64_t n_atoms = -1;
  std::size_t line_no = 0;
  bool in_atoms = false;
  std::vector<std::array<double, 2>> pos;
  std::vector<bool> seen;
  auto where = [&]() { return file.string() + ":" + std::to_string(line_no) + ": "; };
  while (std::getline(in, line)) {
    ++line_no;
    const auto hash = line.find('#');
    const std::string body = line.substr(0, hash);
    std::istringstream s(body);
    if (!in_atoms) {
      std::int64_t v;
      std::string word;
      if (body.find("atoms") != std::string::npos && (s >> v) && (s >> word) && word == "atoms") {
        n_atoms = v;
        pos.assign(static_cast<std::size_t>(v), {0.0, 0.0});
        seen.assign(static_cast<std::size_t>(v), false);
      } else if (body.rfind("Atoms", 0) == 0) {
        if (n_atoms < 0) throw ParameterError(where() + "Atoms section before the atom count");
        in_atoms = true;
      }
      continue;
    }
    std::int64_t id, type;
    double diameter, density, x, y, z;
    if (!(s >> id)) {
      if (body.find_first_not_of(" \t\r") == std::string::npos) {
        if (std::count(seen.begin(), seen.end(), true) == n_atoms) break;
        continue;
      }
      break;  // next section
    }
    if (!(s >> type >> diameter >> density >> x >> y >> z)) {
      throw ParameterError(where() + "expected 'id type diameter density x y z'");
    }
    if (id < 1 || id > n_atoms || seen[static_cast<std::size_t>(id - 1)]) {
      throw ParameterError(where() + "atom id " + std::to_string(id) + " out of range or repeated");
    }
    if (std::abs(diameter - particles.diameter) > 1e-9 * particles.diameter ||
        std::abs(density - particles.density) > 1e-9 * particles.density) {
      throw ParameterError(where() + "diameter " + std::to_string(diameter) + " m / density " +
                           std::to_string(density) +
                           " kg/m^3 differ from particles.diameter / particles.density "
                           "(the DEM is monodisperse)");
    }
    pos[static_cast<std::size_t>(id - 1)] = {x, y};
    seen[static_cast<std::size_t>(id - 1)] = true;
  }
  if (n_atoms <= 0 || std::count(seen.begin(), seen.end(), true) != n_atoms) {
    throw ParameterError(file.string() + ": Atoms section missing or incomplete");
  }
  ParticleSet out;
  for (const auto& p : pos) out.add(p[0], p[1]);
  return out;
}

SettleReport settle(DemSystem& system, const SettleParameters& p) {
  if (!(p.kinetic_energy_threshold > 0.0) || p.chunk_steps <= 0 || p.max_chunks <= 0) {
    throw ParameterError("settle: need kinetic_energy_threshold > 0 J (got " +
                         std::to_string(p.kinetic_energy_threshold) +
                         "), chunk_steps > 0 and max_chunks > 0");
  }
  SettleReport report;
  for (std::int64_t c = 0; c < p.max_chunks; ++c) {
    system.run(p.chunk_steps);
    report.steps += p.chunk_steps;
    report.kinetic_energy = system.energies().kinetic();
    if (report.kinetic_energy < p.kinetic_energy_threshold) {
      report.settled = true;
      break;
    }
  }
  return report;
}

}  // namespace voidwave::dem
