// The scene keys and sections (scene.hpp): the data files common/schema/scene.toml (the
// shared and continuum keys) and common/schema/dem.toml (the CFD-DEM solver's), built in
// (builtin_scenes.cpp.in) and read once, at first use, into the KeySpec and SectionSpec
// tables, whose strings live here for the program's life. The files say what each field
// means; a file this build cannot read is a defect of the build (std::logic_error).
#include <toml++/toml.h>

#include <charconv>
#include <deque>
#include <stdexcept>
#include <string>
#include <utility>

#include "voidwave/common/scene.hpp"

namespace voidwave {
extern const char* const kSceneSchema;
extern const char* const kSceneSchemaDem;

namespace {

struct Schema {
  std::deque<std::string> strings;  // what the string_views of the tables point into
  std::vector<SectionSpec> sections;
  std::vector<KeySpec> keys;
};

class SchemaReader {
 public:
  SchemaReader(Schema& schema, std::string_view file) : s_(schema), file_(file) {}

  void read(std::string_view text) {
    toml::table t;
    try {
      t = toml::parse(text, file_);
    } catch (const toml::parse_error& e) {
      broken("", e.what());
    }
    if (const toml::array* sections = t["section"].as_array())
      for (const toml::node& n : *sections) section(table(n, "section"));
    if (const toml::array* keys = t["key"].as_array())
      for (const toml::node& n : *keys) key(table(n, "key"));
  }

 private:
  [[noreturn]] void broken(std::string_view path, const std::string& what) const {
    throw std::logic_error("the built-in scene schema common/schema/" + std::string(file_) +
                           (path.empty() ? "" : ", " + std::string(path)) + ": " + what);
  }
  const toml::table& table(const toml::node& n, std::string_view what) const {
    if (const toml::table* t = n.as_table()) return *t;
    broken(what, "not a table");
  }
  std::string_view keep(std::string v) { return s_.strings.emplace_back(std::move(v)); }
  std::string_view text(const toml::table& t, std::string_view field, bool required,
                        std::string_view path) {
    const toml::node* n = t.get(field);
    if (n == nullptr && !required) return {};
    if (n == nullptr || !n->is_string()) broken(path, std::string(field) + " is not a string");
    return keep(n->as_string()->get());
  }
  bool flag(const toml::table& t, std::string_view field, std::string_view path) const {
    const toml::node* n = t.get(field);
    if (n == nullptr) return false;
    if (!n->is_boolean()) broken(path, std::string(field) + " is not a boolean");
    return n->as_boolean()->get();
  }
  std::vector<std::string_view> strings(const toml::node* n, std::string_view path) {
    std::vector<std::string_view> v;
    if (n == nullptr) return v;
    if (!n->is_array()) broken(path, "a list of strings expected");
    for (const toml::node& e : *n->as_array()) {
      if (!e.is_string()) broken(path, "a list of strings expected");
      v.push_back(keep(e.as_string()->get()));
    }
    return v;
  }
  // "(lo, hi]": ( and ) open, [ and ] closed; lo and hi numbers, inf or -inf.
  ValueRange range(std::string_view r, std::string_view path) const {
    const auto comma = r.find(',');
    if (r.size() < 5 || comma == std::string_view::npos || (r.front() != '(' && r.front() != '[') ||
        (r.back() != ')' && r.back() != ']'))
      broken(path, "range \"" + std::string(r) + "\" is not an interval such as \"(0, 1]\"");
    auto number = [&](std::string_view v) {
      while (!v.empty() && v.front() == ' ') v.remove_prefix(1);
      const bool negative = !v.empty() && v.front() == '-';
      if (v.substr(negative) == "inf")
        return negative ? -std::numeric_limits<double>::infinity()
                        : std::numeric_limits<double>::infinity();
      double x = 0.0;
      const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
      if (ec != std::errc() || end != v.data() + v.size())
        broken(path, "range \"" + std::string(r) + "\": \"" + std::string(v) + "\" is no number");
      return x;
    };
    return {number(r.substr(1, comma - 1)), number(r.substr(comma + 1, r.size() - comma - 2)),
            r.front() == '(', r.back() == ')'};
  }
  ValueKind kind(std::string_view k, std::string_view path) const {
    constexpr std::pair<std::string_view, ValueKind> kinds[] = {
        {"number", ValueKind::number},
        {"integer", ValueKind::integer},
        {"boolean", ValueKind::boolean},
        {"string", ValueKind::string},
        {"number_list", ValueKind::number_list}};
    for (const auto& [name, value] : kinds)
      if (name == k) return value;
    broken(path, "kind \"" + std::string(k) +
                     "\" is none of number, integer, boolean, string, "
                     "number_list");
  }
  void section(const toml::table& t) {
    const std::string_view path = text(t, "path", true, "section");
    s_.sections.push_back({path, flag(t, "implicit", path), text(t, "help", true, path)});
  }
  void key(const toml::table& t) {
    KeySpec k{};
    k.path = text(t, "path", true, "key");
    k.kind = kind(text(t, "kind", true, k.path), k.path);
    k.unit = text(t, "unit", false, k.path);
    k.help = text(t, "help", true, k.path);
    k.default_toml = text(t, "default", false, k.path);
    k.derived = flag(t, "derived", k.path);
    if (const std::string_view r = text(t, "range", false, k.path); !r.empty())
      k.range = range(r, k.path);
    k.choices = strings(t.get("choices"), k.path);
    if (const toml::node* c = t.get("only_if")) {
      const toml::table& only = table(*c, k.path);
      k.only_if = {text(only, "key", true, k.path), strings(only.get("values"), k.path)};
    }
    s_.keys.push_back(std::move(k));
  }

  Schema& s_;
  std::string_view file_;
};

const Schema& schema() {
  static const Schema s = [] {
    Schema r;
    SchemaReader(r, "scene.toml").read(kSceneSchema);
    SchemaReader(r, "dem.toml").read(kSceneSchemaDem);
    return r;
  }();
  return s;
}

}  // namespace

const std::vector<SectionSpec>& scene_sections() { return schema().sections; }
const std::vector<KeySpec>& scene_keys() { return schema().keys; }

}  // namespace voidwave
