#pragma once
// Scenes: one TOML file describes a physical case for every model (DESIGN.md "Scenes").
// Reading is strict and happens before any work: an unknown key, a wrong type, a value out
// of range, a key that does not apply to the chosen model, or malformed TOML is an
// InputError naming the source (file:line or the --set argument), the key, the value and
// the allowed range. After reading, every key of every present section has a value
// (defaults filled in), so modules read numbers without checking again.
#include <toml++/toml.h>

#include <cstdint>
#include <filesystem>
#include <limits>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace voidwave {

enum class ValueKind { number, integer, boolean, string, number_list };

struct ValueRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;  // true: lo itself is not allowed
  bool hi_open = false;
  bool contains(double x) const;
  std::string describe() const;  // "(0, 10]"
};

// A key that applies only when a selector key (a string) has one of the given values.
struct KeyCondition {
  std::string_view selector;               // e.g. "closures.particle_pressure.model"; empty: always
  std::vector<std::string_view> values{};  // e.g. {"linear"}
};

struct KeySpec {
  std::string_view path;  // dotted, e.g. "fluid.superficial_velocity"
  ValueKind kind;
  std::string_view unit;          // SI unit, "" for dimensionless
  std::string_view help;          // what it is, and why its default is what it is
  std::string_view default_toml;  // TOML literal; "" = none (required unless derived)
  bool derived = false;           // absent: the module derives it and reports the value
  ValueRange range{};
  std::vector<std::string_view> choices{};  // allowed strings (kind == string)
  KeyCondition only_if{};
};

struct SectionSpec {
  std::string_view path;
  bool implicit;  // true: always present with defaults; false: present only if written
  std::string_view help;
};

const std::vector<KeySpec>& scene_keys();
const std::vector<SectionSpec>& scene_sections();
const KeySpec* find_key(std::string_view path);

// Throws InputError unless `value` is allowed for numeric key `key`; `origin` names where
// the value came from ("seed.toml:12", "--x", ...).
void check_number(std::string_view key, double value, std::string_view origin);

class Scene {
 public:
  // overrides: "key=value" strings from --set; value is TOML ("0.018", "false", "\"linear\"");
  // a bare word that is not valid TOML is taken as a string.
  static Scene from_file(const std::filesystem::path& path,
                         const std::vector<std::string>& overrides = {});
  static Scene from_string(std::string_view toml_text, std::string source_name,
                           const std::vector<std::string>& overrides = {});
  // The built-in seed case (scenes/seed.toml, compiled in): PHYSICS.md §1, U = 0.030 m/s.
  static Scene builtin_seed(const std::vector<std::string>& overrides = {});
  // The seed's CFD-DEM case (scenes/seed-dem-u030-vibrated.toml, compiled in): the
  // pipeline's default scene.
  static Scene builtin_seed_dem(const std::vector<std::string>& overrides = {});
  static std::string_view builtin_seed_dem_text();

  double number(std::string_view key) const;
  std::int64_t integer(std::string_view key) const;
  bool boolean(std::string_view key) const;
  std::string string(std::string_view key) const;
  std::vector<double> numbers(std::string_view key) const;  // number_list keys
  bool has(std::string_view key) const;
  bool has_section(std::string_view section) const;

  const std::string& source() const { return source_; }
  std::string to_toml() const;     // the resolved scene
  nlohmann::json to_json() const;  // the resolved scene as a JSON object
  std::string hash() const;        // 16 hex digits, FNV-1a of to_toml()

 private:
  Scene(toml::table table, std::string source)
      : table_(std::move(table)), source_(std::move(source)) {}
  const toml::node& leaf(std::string_view key) const;

  toml::table table_;
  std::string source_;
};

// The keys every command's summary JSON carries: "command", "scene_source", "scene_hash"
// and the resolved "scene".
void add_scene_keys(nlohmann::json& j, const std::string& command, const Scene& scene);

}  // namespace voidwave
