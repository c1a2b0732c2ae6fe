#include "voidwave/dem/lammps_dump.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>

#include "voidwave/common/error.hpp"
#include "voidwave/common/io.hpp"

namespace voidwave::dem {
namespace fs = std::filesystem;
namespace {

constexpr const char* kAxes[3] = {"x", "y", "z"};

std::string raw_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open (" + std::strerror(errno) + ")");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool gzipped(const fs::path& file) { return file.extension() == ".gz"; }

// The text of a dump: the file itself, or `gzip -dc` of a .gz (a public tool, no library).
std::string dump_text(const fs::path& file, const std::string& bytes) {
  if (!gzipped(file)) return bytes;
  std::string quoted = "'";
  for (char c : file.string()) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  quoted += "'";
  std::FILE* p = ::popen(("gzip -dc -- " + quoted + " 2>/dev/null").c_str(), "r");
  if (p == nullptr) throw InputError(file.string() + ": cannot run gzip -dc to read it");
  std::string text;
  char buf[65536];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) text.append(buf, n);
  const int status = ::pclose(p);
  // A truncated .gz still yields the text before the cut (gzip exits 1 with "unexpected end
  // of file"): the frame parser then reports the truncated frame itself.
  if (text.empty() && status != 0)
    throw InputError(file.string() + ": gzip -dc failed (status " + std::to_string(status) +
                     "): not a gzip file, or gzip is not on PATH");
  return text;
}

class Lines {
 public:
  Lines(const std::string& text) : text_(text) {}
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = text_.find('\n', pos_);
    const std::size_t stop = end == std::string::npos ? text_.size() : end;
    line = std::string_view(text_).substr(pos_, stop - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    // A last line without its newline may be cut mid-number: it counts as missing.
    complete_ = end != std::string::npos;
    pos_ = end == std::string::npos ? text_.size() : end + 1;
    ++number_;
    return true;
  }
  bool last_complete() const { return complete_; }
  int number() const { return number_; }

 private:
  const std::string& text_;
  std::size_t pos_ = 0;
  int number_ = 0;
  bool complete_ = true;
};

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
  return out;
}

bool parse_double(std::string_view token, double& value) {
  const std::string s(token);
  char* end = nullptr;
  value = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0';
}

bool parse_integer(std::string_view token, std::int64_t& value) {
  const std::string s(token);
  char* end = nullptr;
  errno = 0;
  value = std::strtoll(s.c_str(), &end, 10);
  return end != s.c_str() && *end == '\0' && errno == 0;
}

struct Truncated {
  std::string what;
  std::optional<std::int64_t> timestep;  // when it was read
};

// Column indices of one ATOMS header.
struct Columns {
  int id = -1;
  std::array<int, 3> position{-1, -1, -1}, velocity{-1, -1, -1};
  int radius = -1, diameter = -1, mass = -1, stress = -1;
  std::string stress_compute;
  std::vector<std::string> names;
};

Columns find_columns(const std::vector<std::string_view>& header, const DumpReadOptions& o,
                     const std::string& where) {
  Columns c;
  for (std::size_t k = 2; k < header.size(); ++k) c.names.emplace_back(header[k]);
  auto index = [&](std::string_view name) {
    for (std::size_t k = 0; k < c.names.size(); ++k)
      if (c.names[k] == name) return static_cast<int>(k);
    return -1;
  };
  std::string have;
  for (const auto& n : c.names) have += (have.empty() ? "" : " ") + n;
  auto missing = [&](const std::string& name) {
    return InputError(
        where + ": ITEM: ATOMS has no column '" + name +
        "' (voidwave import lammps needs id, x y z (or xu yu zu), vx vy vz and radius or "
        "diameter; the dump has: " +
        have + "); add it to the dump custom command");
  };
  c.id = index("id");
  if (c.id < 0) throw missing("id");
  for (int a = 0; a < 3; ++a) {
    const std::string axis = kAxes[a];
    c.position[a] = index(axis) >= 0 ? index(axis) : index(axis + "u");
    if (c.position[a] < 0) throw missing(axis);
    c.velocity[a] = index("v" + axis);
    if (c.velocity[a] < 0) throw missing("v" + axis);
  }
  c.radius = index("radius");
  c.diameter = index("diameter");
  if (c.radius < 0 && c.diameter < 0) throw missing("radius");
  c.mass = index("mass");
  // Stress computes: c_ID[1] ... c_ID[6] all present.
  std::map<std::string, int> components;
  for (const std::string& n : c.names) {
    if (!n.starts_with("c_") || n.size() < 6 || n.back() != ']') continue;
    const std::size_t open = n.rfind('[');
    if (open == std::string::npos) continue;
    const std::string k = n.substr(open + 1, n.size() - open - 2);
    if (k.size() == 1 && k[0] >= '1' && k[0] <= '6')
      components[n.substr(2, open - 2)] |= 1 << (k[0] - '1');
  }
  std::vector<std::string> candidates;
  for (const auto& [id, mask] : components)
    if (mask == 0x3f) candidates.push_back(id);
  static constexpr const char* kComponent[3] = {"[1]", "[2]", "[3]"};  // xx, yy, zz
  const std::string component = kComponent[o.vertical_axis];
  if (!o.stress_compute.empty()) {
    c.stress = index("c_" + o.stress_compute + component);
    if (c.stress < 0)
      throw InputError(
          where + ": --stress-compute " + o.stress_compute + ": no column c_" + o.stress_compute +
          component + " (the " + kAxes[o.vertical_axis] + kAxes[o.vertical_axis] +
          " component of compute stress/atom for the vertical axis; the dump has: " + have + ")");
    c.stress_compute = o.stress_compute;
  } else if (candidates.size() == 1) {
    c.stress_compute = candidates.front();
    c.stress = index("c_" + c.stress_compute + component);
  } else if (candidates.size() > 1) {
    std::string list;
    for (const auto& id : candidates) list += (list.empty() ? "" : ", ") + id;
    throw InputError(where + ": several computes with six components c_ID[1]..c_ID[6] (" + list +
                     "): name the stress/atom one with --stress-compute ID");
  }
  return c;
}

// Reads the next frame; false at the end of the text. Throws Truncated (the text ends inside
// the frame) or InputError (a malformed frame).
bool read_frame(Lines& lines, const std::string& file, const DumpReadOptions& o, DumpFrame& f,
                Columns& columns) {
  std::string_view line;
  auto where = [&] { return file + ":" + std::to_string(lines.number()); };
  std::optional<std::int64_t> step;
  auto need = [&](const char* what) {
    if (!lines.next(line) || !lines.last_complete())
      throw Truncated{std::string("the file ends inside the frame (before ") + what + ")", step};
  };
  do {
    if (!lines.next(line)) return false;
  } while (split(line).empty());
  f = DumpFrame{};
  if (line.starts_with("ITEM: TIME") && !line.starts_with("ITEM: TIMESTEP")) {
    need("the time");
    if (!parse_double(split(line).empty() ? std::string_view() : split(line)[0], f.time))
      throw InputError(where() + ": ITEM: TIME is followed by '" + std::string(line) +
                       "', not a number");
    need("ITEM: TIMESTEP");
  }
  if (!line.starts_with("ITEM: TIMESTEP"))
    throw InputError(where() + ": expected ITEM: TIMESTEP, found '" +
                     std::string(line.substr(0, 60)) +
                     "' (is this a LAMMPS dump custom text file?)");
  need("the timestep");
  const auto ts = split(line);
  if (ts.empty() || !parse_integer(ts[0], f.timestep))
    throw InputError(where() + ": ITEM: TIMESTEP is followed by '" + std::string(line) +
                     "', not an integer");
  step = f.timestep;
  need("ITEM: NUMBER OF ATOMS");
  if (!line.starts_with("ITEM: NUMBER OF ATOMS"))
    throw InputError(where() + ": timestep " + std::to_string(f.timestep) +
                     ": expected ITEM: NUMBER OF ATOMS");
  need("the number of atoms");
  std::int64_t n = 0;
  const auto nt = split(line);
  if (nt.empty() || !parse_integer(nt[0], n) || n < 0)
    throw InputError(where() + ": timestep " + std::to_string(f.timestep) +
                     ": the number of atoms '" + std::string(line) + "' is not an integer >= 0");
  need("ITEM: BOX BOUNDS");
  if (!line.starts_with("ITEM: BOX BOUNDS"))
    throw InputError(where() + ": timestep " + std::to_string(f.timestep) +
                     ": expected ITEM: BOX BOUNDS");
  const auto bb = split(line);
  if (bb.size() != 6)
    throw InputError(
        where() + ": timestep " + std::to_string(f.timestep) + ": '" + std::string(line) +
        "': a triclinic box (xy xz yz) or a box without its three boundary flags is not supported "
        "(allowed: ITEM: BOX BOUNDS with three flags such as pp pp ff)");
  for (int a = 0; a < 3; ++a) {
    f.boundary[a] = std::string(bb[3 + a]);
    need("the box bounds");
    const auto lohi = split(line);
    if (lohi.size() != 2 || !parse_double(lohi[0], f.box[a][0]) ||
        !parse_double(lohi[1], f.box[a][1]) || !(f.box[a][1] > f.box[a][0]))
      throw InputError(where() + ": timestep " + std::to_string(f.timestep) + ": box bounds '" +
                       std::string(line) + "' for " + kAxes[a] + ": expected two numbers lo < hi");
  }
  need("ITEM: ATOMS");
  const auto header = split(line);
  if (header.size() < 2 || header[0] != "ITEM:" || header[1] != "ATOMS")
    throw InputError(where() + ": timestep " + std::to_string(f.timestep) +
                     ": expected ITEM: ATOMS, found '" + std::string(line.substr(0, 60)) + "'");
  columns = find_columns(header, o, where() + ": timestep " + std::to_string(f.timestep));
  const std::size_t count = static_cast<std::size_t>(n);
  f.id.resize(count);
  for (int a = 0; a < 3; ++a) f.position[a].resize(count), f.velocity[a].resize(count);
  f.diameter.resize(count);
  if (columns.mass >= 0) f.mass.resize(count);
  if (columns.stress >= 0) f.stress.resize(count);
  f.stress_compute = columns.stress_compute;
  std::vector<double> values(columns.names.size());
  for (std::size_t i = 0; i < count; ++i) {
    if (!lines.next(line) || !lines.last_complete())
      throw Truncated{"the file ends after " + std::to_string(i) + " of its " +
                          std::to_string(count) + " atom lines",
                      step};
    const auto tokens = split(line);
    if (tokens.size() != values.size())
      throw InputError(where() + ": timestep " + std::to_string(f.timestep) +
                       ": an atom line has " + std::to_string(tokens.size()) + " values for the " +
                       std::to_string(values.size()) + " columns of ITEM: ATOMS");
    for (std::size_t k = 0; k < tokens.size(); ++k)
      if (static_cast<int>(k) != columns.id && !parse_double(tokens[k], values[k]))
        throw InputError(where() + ": timestep " + std::to_string(f.timestep) + ": column '" +
                         columns.names[k] + "' holds '" + std::string(tokens[k]) +
                         "', not a number");
    if (!parse_integer(tokens[columns.id], f.id[i]))
      throw InputError(where() + ": timestep " + std::to_string(f.timestep) +
                       ": column 'id' holds '" + std::string(tokens[columns.id]) +
                       "', not an integer");
    for (int a = 0; a < 3; ++a) {
      f.position[a][i] = values[columns.position[a]];
      f.velocity[a][i] = values[columns.velocity[a]];
    }
    f.diameter[i] = columns.radius >= 0 ? 2.0 * values[columns.radius] : values[columns.diameter];
    if (columns.mass >= 0) f.mass[i] = values[columns.mass];
    if (columns.stress >= 0) f.stress[i] = values[columns.stress];
    for (std::size_t k = 0; k < tokens.size(); ++k)
      if (static_cast<int>(k) != columns.id && !std::isfinite(values[k]))
        throw InputError(where() + ": timestep " + std::to_string(f.timestep) + ": atom " +
                         std::to_string(f.id[i]) + ": column '" + columns.names[k] +
                         "' = " + std::string(tokens[k]) + " (allowed: finite numbers)");
  }
  return true;
}

}  // namespace

std::int64_t first_dump_timestep(const fs::path& file) {
  const std::string text = dump_text(file, raw_bytes(file));
  Lines lines(text);
  std::string_view line;
  while (lines.next(line)) {
    if (!line.starts_with("ITEM: TIMESTEP")) continue;
    std::int64_t step = 0;
    if (lines.next(line) && !split(line).empty() && parse_integer(split(line)[0], step))
      return step;
    break;
  }
  throw InputError(file.string() +
                   ": no ITEM: TIMESTEP (not a LAMMPS dump custom text file, or empty)");
}

DumpFileInfo read_dump_file(const fs::path& file, const DumpReadOptions& options,
                            const std::function<void(const DumpFrame&)>& on_frame,
                            std::vector<std::string>& warnings) {
  const std::string bytes = raw_bytes(file);
  DumpFileInfo info{file, fnv1a_hex(bytes), 0, 0, 0, {}, {}};
  const std::string text = dump_text(file, bytes);
  Lines lines(text);
  DumpFrame frame;
  Columns columns;
  std::int64_t previous = 0;
  for (;;) {
    const int start_line = lines.number() + 1;
    try {
      if (!read_frame(lines, file.string(), options, frame, columns)) break;
    } catch (const Truncated& t) {
      const std::string what =
          file.string() + ":" + std::to_string(start_line) + ": the frame" +
          (t.timestep ? " at timestep " + std::to_string(*t.timestep) : std::string()) +
          " is truncated: " + t.what;
      if (!options.last_file)
        throw InputError(what +
                         "; only the last frame of the last file of a series may be incomplete");
      warnings.push_back(what + "; left out");
      break;
    }
    if (info.frames > 0 && frame.timestep <= previous)
      throw InputError(
          file.string() + ":" + std::to_string(start_line) + ": timestep " +
          std::to_string(frame.timestep) + " follows timestep " + std::to_string(previous) +
          ": timesteps out of order (allowed: increasing; a restarted run that wrote some "
          "steps twice? keep one copy)");
    if (info.frames == 0) {
      info.first_timestep = frame.timestep;
      info.columns = columns.names;
      info.stress_compute = columns.stress_compute;
    }
    previous = info.last_timestep = frame.timestep;
    ++info.frames;
    on_frame(frame);
  }
  if (info.frames == 0 && warnings.empty())
    throw InputError(file.string() +
                     ": no frame (an empty file, or not a LAMMPS dump custom text file)");
  return info;
}

std::vector<fs::path> expand_dump_arguments(const std::vector<std::string>& arguments) {
  std::vector<fs::path> files;
  for (const std::string& a : arguments) {
    const fs::path p(a);
    if (a.find('*') == std::string::npos) {
      if (!fs::is_regular_file(p)) throw InputError(a + ": no such dump file");
      files.push_back(p);
      continue;
    }
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    const std::string pattern = p.filename().string();
    if (p.parent_path().string().find('*') != std::string::npos || !fs::is_directory(dir))
      throw InputError(a + ": a '*' pattern is matched in one existing directory (" + dir.string() +
                       ")");
    std::size_t matched = 0;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && ::fnmatch(pattern.c_str(), e.path().filename().c_str(), 0) == 0) {
        files.push_back(p.has_parent_path() ? dir / e.path().filename() : e.path().filename());
        ++matched;
      }
    if (matched == 0) throw InputError(a + ": the pattern matches no file in " + dir.string());
  }
  std::vector<std::pair<std::int64_t, fs::path>> keyed;
  for (const fs::path& f : files) keyed.emplace_back(first_dump_timestep(f), f);
  std::stable_sort(keyed.begin(), keyed.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<fs::path> out;
  for (std::size_t i = 0; i < keyed.size(); ++i) {
    if (i > 0 && keyed[i].first == keyed[i - 1].first)
      throw InputError(keyed[i].second.string() + " and " + keyed[i - 1].second.string() +
                       " both start at timestep " + std::to_string(keyed[i].first) +
                       " (the same file twice, or two runs mixed): give each frame once");
    out.push_back(keyed[i].second);
  }
  return out;
}

bool LammpsRunFacts::StressCompute::includes_kinetic() const {
  return keywords.empty() || std::find(keywords.begin(), keywords.end(), "ke") != keywords.end();
}

const LammpsRunFacts::StressCompute* LammpsRunFacts::stress_compute(const std::string& id) const {
  const StressCompute* found = nullptr;
  for (const StressCompute& c : stress_computes)
    if (c.id == id) found = &c;  // the last definition wins, as in LAMMPS
  return found;
}

LammpsRunFacts read_lammps_run_facts(const fs::path& file) {
  std::ifstream in(file);
  if (!in)
    throw InputError(file.string() + ": cannot open the LAMMPS input or log (" +
                     std::strerror(errno) + ")");
  LammpsRunFacts facts;
  facts.file = file;
  int number = 0;
  for (std::string raw; std::getline(in, raw);) {
    ++number;
    std::string_view line(raw);
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos)
      line = line.substr(0, hash);
    if (line.find('$') != std::string_view::npos) continue;  // echoed again, expanded, in a log
    const auto t = split(line);
    if (t.empty()) continue;
    if (t[0] == "units" && t.size() == 2) {
      facts.units = std::string(t[1]);
      facts.units_line = number;
    } else if (t[0] == "timestep" && t.size() == 2) {
      double dt = 0.0;
      if (!parse_double(t[1], dt) || !(dt > 0.0))
        throw InputError(file.string() + ":" + std::to_string(number) + ": timestep " +
                         std::string(t[1]) + ": not a positive number");
      facts.time_steps.push_back({dt, number});
    } else if (t[0] == "compute" && t.size() >= 5 && t[3] == "stress/atom") {
      LammpsRunFacts::StressCompute c{std::string(t[1]), std::string(t[4]), {}, number};
      for (std::size_t k = 5; k < t.size(); ++k) c.keywords.emplace_back(t[k]);
      facts.stress_computes.push_back(std::move(c));
    }
  }
  return facts;
}

}  // namespace voidwave::dem
