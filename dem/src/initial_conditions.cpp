#include "voidwave/dem/initial_conditions.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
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
