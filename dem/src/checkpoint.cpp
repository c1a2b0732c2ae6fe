// Checkpoint / restart of the complete DemSystem state.
//
// Format (native endianness, checked on read): magic "VWDEMCK1", uint32 format version,
// uint32 byte-order mark, the DemParameters doubles in a fixed order, the piston state,
// the step counter, the particle arrays in storage order, the neighbour list with its
// tangential history, the held external force; version 2 adds an attachment (the caller's
// bytes, e.g. the CFD-DEM fluid state, coupling.hpp) and ends with an FNV-1a 64 checksum
// of everything before it, so a corrupt or truncated file is refused, never half-read;
// version 3 stores the piston's frequency f where 1 and 2 stored 2 pi f (the piston is a
// PistonMotion, common/piston.hpp, whose angular frequency is derived, not stored);
// version 4 adds the pair forces of the last step after the tangential history (no step
// reads them, the contact stress of an output row at the checkpoint's step does: a run
// that begins its production from a checkpoint writes that row, run.cpp).
// Everything a step reads is stored, so a restarted run performs the same floating-point
// operations in the same order as the original one. Versions 1 to 3 are still read (the
// piston frequency of 1 and 2 is 2 pi f / 2 pi, which may differ from f in the last bit;
// their pair forces are zero until the first step).
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>

#include "voidwave/common/bytes.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/dem/system.hpp"

namespace voidwave::dem {
namespace {

constexpr char kMagic[8] = {'V', 'W', 'D', 'E', 'M', 'C', 'K', '1'};
constexpr std::uint32_t kVersion = 4;

// The checksum of dem.ckpt: FNV-1a 64 (common/io.hpp) from this basis, the standard offset
// basis with its last digit lost. Kept: any basis makes as good a checksum, and it is what
// every checkpoint written so far carries.
constexpr std::uint64_t kChecksumBasis = 1469598103934665603ull;
std::uint64_t checksum(const char* p, std::size_t n) {
  return fnv1a(std::string_view(p, n), kChecksumBasis);
}
constexpr std::uint32_t kByteOrder = 0x01020304u;

// The parameters in the table's order (parameters.hpp), the checkpoint's layout.
template <class F>
void for_each_parameter(DemParameters& p, F&& f) {
  for (const DemParameterField& field : dem_parameter_fields()) f(field.field(p));
}

// The reader of a checkpoint's fields: a shortfall is a CheckpointError naming the file.
ByteReader checkpoint_reader(std::string_view bytes, const std::filesystem::path& file) {
  return ByteReader(bytes, [name = file.string()](const std::string& what) {
    throw CheckpointError(name + ": corrupt or incomplete checkpoint (" + what + ")");
  });
}

}  // namespace

void DemSystem::save_checkpoint(const std::filesystem::path& file) const {
  save_checkpoint(file, std::string());
}

void DemSystem::save_checkpoint(const std::filesystem::path& file,
                                const std::string& attachment) const {
  ByteWriter w;
  w.raw(kMagic, sizeof kMagic);
  w.value(kVersion);
  w.value(kByteOrder);
  DemParameters p = params_;
  for_each_parameter(p, [&](double& v) { w.value(v); });
  w.value(piston_.amplitude);
  w.value(piston_.frequency);
  w.value(piston_on_time_);
  w.value(step_);
  w.value(rebuilds_);
  w.value(static_cast<std::uint64_t>(size()));
  w.array(id_);
  for (const auto* v : {&x_, &z_, &vx_, &vz_, &spin_, &fx_, &fz_, &torque_, &x_ref_, &z_ref_,
                        &xi_left_, &xi_right_, &xi_piston_}) {
    w.array(*v);
  }
  w.array(row_begin_);
  w.array(partner_);
  w.array(xi_pair_);
  w.array(reaction_x_);
  w.array(reaction_z_);
  // 0: no external force; 1: forces (m_a = 0); 2: forces and per-particle inertia.
  const bool inertia =
      has_external_ && std::any_of(ext_gravity_factor_.begin(), ext_gravity_factor_.end(),
                                   [](double f) { return f != 1.0; });
  w.value(static_cast<std::uint8_t>(!has_external_ ? 0 : inertia ? 2 : 1));
  if (has_external_) {
    w.array(ext_fx_);
    w.array(ext_fz_);
  }
  if (inertia) {
    w.array(ext_inv_mass_);
    w.array(ext_gravity_factor_);
  }
  w.value(static_cast<std::uint64_t>(attachment.size()));
  w.raw(attachment.data(), attachment.size());
  w.value(checksum(w.bytes().data(), w.bytes().size()));

  const std::filesystem::path tmp = file.string() + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw CheckpointError("cannot open " + tmp.string() + " for writing");
  const auto& bytes = w.bytes();
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() &&
                  std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  if (std::fclose(f) != 0 || !ok) {
    std::filesystem::remove(tmp);
    throw CheckpointError("writing " + tmp.string() + " failed (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec)
    throw CheckpointError("renaming " + tmp.string() + " to " + file.string() + ": " +
                          ec.message());
}

DemSystem DemSystem::load_checkpoint(const std::filesystem::path& file,
                                     const ExecutionOptions& execution) {
  return load_checkpoint(file, execution, nullptr);
}

DemSystem DemSystem::load_checkpoint(const std::filesystem::path& file,
                                     const ExecutionOptions& execution, std::string* attachment) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw CheckpointError("cannot open checkpoint " + file.string());
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::uint32_t version = 0;
  if (bytes.size() >= sizeof kMagic + sizeof version &&
      std::memcmp(bytes.data(), kMagic, sizeof kMagic) == 0)
    std::memcpy(&version, bytes.data() + sizeof kMagic, sizeof version);
  if (version > kVersion)
    throw CheckpointError(file.string() + ": format version " + std::to_string(version) +
                          ", this build reads 1 to " + std::to_string(kVersion));
  if (version >= 2) {
    std::uint64_t stored = 0;
    if (bytes.size() < sizeof kMagic + 8 + sizeof stored)
      throw CheckpointError(file.string() + ": truncated file");
    std::memcpy(&stored, bytes.data() + bytes.size() - sizeof stored, sizeof stored);
    if (checksum(bytes.data(), bytes.size() - sizeof stored) != stored)
      throw CheckpointError(file.string() +
                            ": checksum mismatch (the file is corrupt or truncated); restart "
                            "from an intact checkpoint or run from the start");
    bytes.resize(bytes.size() - sizeof stored);
  }
  ByteReader r = checkpoint_reader(bytes, file);
  char magic[sizeof kMagic];
  r.take(magic, sizeof magic);
  if (std::memcmp(magic, kMagic, sizeof kMagic) != 0) {
    throw CheckpointError(file.string() + " is not a voidwave DEM checkpoint");
  }
  if (const auto v = r.value<std::uint32_t>(); v == 0 || v > kVersion) {
    throw CheckpointError(file.string() + ": format version " + std::to_string(v) +
                          ", this build reads 1 to " + std::to_string(kVersion));
  }
  if (r.value<std::uint32_t>() != kByteOrder) {
    throw CheckpointError(file.string() + ": written on a machine of other byte order");
  }
  DemParameters p;
  for_each_parameter(p, [&](double& v) { v = r.value<double>(); });
  DemSystem s(p, execution);
  s.piston_.amplitude = r.value<double>();
  s.piston_.frequency = r.value<double>();
  if (version < 3) s.piston_.frequency /= 2.0 * std::numbers::pi;  // stored 2 pi f
  s.piston_on_time_ = r.value<double>();
  s.step_ = r.value<std::int64_t>();
  s.rebuilds_ = r.value<std::int64_t>();
  const auto n = r.value<std::uint64_t>();
  s.id_ = r.array<std::vector<std::int64_t>>(n);
  for (auto* v : {&s.x_, &s.z_, &s.vx_, &s.vz_, &s.spin_, &s.fx_, &s.fz_, &s.torque_, &s.x_ref_,
                  &s.z_ref_, &s.xi_left_, &s.xi_right_, &s.xi_piston_}) {
    *v = r.array<std::vector<double>>(n);
  }
  s.row_begin_ = r.array<std::vector<std::int32_t>>(n + 1);
  s.partner_ = r.array_any<std::vector<std::int32_t>>();
  s.xi_pair_ = r.array<std::vector<double>>(s.partner_.size());
  std::vector<double> reaction_x, reaction_z;
  if (version >= 4) {
    reaction_x = r.array<std::vector<double>>(s.partner_.size());
    reaction_z = r.array<std::vector<double>>(s.partner_.size());
  }
  const auto external = r.value<std::uint8_t>();
  s.has_external_ = external != 0;
  if (s.has_external_) {
    s.ext_fx_ = r.array<std::vector<double>>(n);
    s.ext_fz_ = r.array<std::vector<double>>(n);
  }
  if (external == 2) {
    s.ext_inv_mass_ = r.array<std::vector<double>>(n);
    s.ext_gravity_factor_ = r.array<std::vector<double>>(n);
  } else if (s.has_external_) {
    s.ext_inv_mass_.assign(n, s.inv_mass_);
    s.ext_gravity_factor_.assign(n, 1.0);
  }
  std::string extra;
  if (version >= 2) {
    const auto size = r.value<std::uint64_t>();
    extra.resize(r.remaining() >= size ? size : 0);
    if (r.remaining() < size) throw CheckpointError(file.string() + ": truncated attachment");
    r.take(extra.data(), size);
  }
  if (attachment != nullptr)
    *attachment = std::move(extra);
  else if (!extra.empty())
    throw CheckpointError(file.string() +
                          " carries a CFD-DEM fluid state: it is the checkpoint of a fluidized "
                          "run, restart it with the scene that has the [fluid] section");
  if (!r.at_end()) throw CheckpointError(file.string() + ": trailing data");
  if (s.row_begin_.front() != 0 ||
      static_cast<std::size_t>(s.row_begin_.back()) != s.partner_.size()) {
    throw CheckpointError(file.string() + ": inconsistent neighbour list");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (s.row_begin_[i + 1] < s.row_begin_[i]) {
      throw CheckpointError(file.string() + ": inconsistent neighbour list");
    }
  }
  for (const auto j : s.partner_) {
    if (j < 0 || static_cast<std::uint64_t>(j) >= n) {
      throw CheckpointError(file.string() + ": neighbour index out of range");
    }
  }
  s.prepare_pair_buffers();
  if (version >= 4) s.reaction_x_ = std::move(reaction_x), s.reaction_z_ = std::move(reaction_z);
  return s;
}

}  // namespace voidwave::dem
