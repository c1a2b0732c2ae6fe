#include "voidwave/common/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "voidwave/common/error.hpp"
#include "voidwave/common/io.hpp"

namespace voidwave {

extern const char* const kBuiltinSeedScene;     // generated from scenes/seed.toml
extern const char* const kBuiltinSeedDemScene;  // ... and scenes/seed-dem-u030-vibrated.toml

bool ValueRange::contains(double x) const {
  // Every scene number is a physical value: NaN and +-inf are never allowed, even where a
  // bound is infinite (TOML can write them: nan, inf).
  if (!std::isfinite(x)) return false;
  if (lo_open ? !(x > lo) : !(x >= lo)) return false;
  if (hi_open ? !(x < hi) : !(x <= hi)) return false;
  return true;
}

std::string ValueRange::describe() const {
  auto num = [](double v) {
    if (std::isinf(v)) return std::string(v > 0 ? "inf" : "-inf");
    std::ostringstream s;
    s << v;
    return s.str();
  };
  return std::string(lo_open || std::isinf(lo) ? "(" : "[") + num(lo) + ", " + num(hi) +
         (hi_open || std::isinf(hi) ? ")" : "]");
}

const KeySpec* find_key(std::string_view path) {
  for (const KeySpec& k : scene_keys())
    if (k.path == path) return &k;
  return nullptr;
}

namespace {

const SectionSpec* find_section(std::string_view path) {
  for (const SectionSpec& s : scene_sections())
    if (s.path == path) return &s;
  return nullptr;
}

std::string_view kind_name(ValueKind kind) {
  switch (kind) {
    case ValueKind::number:
      return "a number";
    case ValueKind::integer:
      return "an integer";
    case ValueKind::boolean:
      return "a boolean (true/false)";
    case ValueKind::string:
      return "a string";
    case ValueKind::number_list:
      return "an array of numbers";
  }
  return "?";
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string suggestion(std::string_view path) {
  std::string best;
  std::size_t best_d = 4;  // suggest only close misspellings
  auto consider = [&](std::string_view candidate) {
    const std::size_t d = edit_distance(path, candidate);
    if (d < best_d) best_d = d, best = std::string(candidate);
  };
  for (const KeySpec& k : scene_keys()) consider(k.path);
  for (const SectionSpec& s : scene_sections()) consider(s.path);
  return best.empty() ? std::string() : " (did you mean '" + best + "'?)";
}

std::string keys_of_section(std::string_view section) {
  std::string out;
  for (const KeySpec& k : scene_keys()) {
    const std::string_view p = k.path;
    if (p.size() > section.size() && p.starts_with(section) && p[section.size()] == '.' &&
        p.find('.', section.size() + 1) == std::string_view::npos)
      out += (out.empty() ? "" : ", ") + std::string(p.substr(section.size() + 1));
  }
  return out;
}

std::string value_text(const toml::node& node) {
  std::ostringstream s;
  if (node.is_string())
    s << '"' << *node.value<std::string>() << '"';
  else if (const auto* v = node.as_floating_point())
    s << std::setprecision(12) << v->get();
  else if (const auto* i = node.as_integer())
    s << i->get();
  else if (const auto* b = node.as_boolean())
    s << (b->get() ? "true" : "false");
  else if (node.is_table())
    s << "a table";
  else if (node.is_array())
    s << "an array";
  return s.str();
}

// Where a node came from: "--set key=value" for overrides, else "file:line".
class Origins {
 public:
  explicit Origins(std::string source) : source_(std::move(source)) {}
  void set_override(const std::string& path, const std::string& arg) {
    overrides_.emplace_back(path, arg);
  }
  std::string of(const std::string& path, const toml::node& node) const {
    for (const auto& [p, arg] : overrides_)
      if (p == path) return "--set " + arg;
    if (node.source().begin.line > 0)
      return source_ + ":" + std::to_string(node.source().begin.line);
    return source_;
  }
  const std::string& source() const { return source_; }
  bool overridden(const std::string& path) const {
    for (const auto& [p, arg] : overrides_)
      if (p == path) return true;
    return false;
  }

 private:
  std::string source_;
  std::vector<std::pair<std::string, std::string>> overrides_;
};

[[noreturn]] void fail(const std::string& origin, const std::string& message) {
  throw InputError(origin + ": " + message);
}

toml::table* ensure_table(toml::table& root, std::string_view dotted, const std::string& origin) {
  toml::table* t = &root;
  std::size_t start = 0;
  while (start <= dotted.size()) {
    const std::size_t dot = dotted.find('.', start);
    const std::string part(
        dotted.substr(start, dot == std::string_view::npos ? dotted.npos : dot - start));
    toml::node* child = t->get(part);
    if (!child) {
      t->insert(part, toml::table{});
      child = t->get(part);
    } else if (!child->is_table()) {
      fail(origin, "'" + std::string(dotted) + "' is not a table");
    }
    t = child->as_table();
    if (dot == std::string_view::npos) break;
    start = dot + 1;
  }
  return t;
}

std::pair<std::string_view, std::string_view> split_last(std::string_view path) {
  const std::size_t dot = path.rfind('.');
  if (dot == std::string_view::npos) return {std::string_view(), path};
  return {path.substr(0, dot), path.substr(dot + 1)};
}

void apply_override(toml::table& root, const std::string& arg, Origins& origins) {
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0)
    fail("--set " + arg, "expected key=value, e.g. --set fluid.superficial_velocity=0.018");
  const std::string key = arg.substr(0, eq);
  const std::string text = arg.substr(eq + 1);
  if (!find_key(key)) fail("--set " + arg, "unknown key '" + key + "'" + suggestion(key));
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    parsed = toml::table{{"v", text}};  // a bare word is a string
  }
  const auto [section, name] = split_last(key);
  toml::table* table = ensure_table(root, section, "--set " + arg);
  table->insert_or_assign(std::string(name), *parsed.get("v"));
  origins.set_override(key, arg);
  // An override that changes a model selector drops the keys of the old model: --set wins
  // over the file (keys given by --set itself are checked as usual).
  if (const std::optional<std::string> chosen = parsed.get("v")->value<std::string>()) {
    for (const KeySpec& k : scene_keys()) {
      if (k.only_if.selector != key) continue;
      if (std::find(k.only_if.values.begin(), k.only_if.values.end(), *chosen) !=
          k.only_if.values.end())
        continue;
      if (origins.overridden(std::string(k.path))) continue;
      const auto [ksec, kname] = split_last(k.path);
      if (toml::node* sec = root.at_path(ksec).node(); sec && sec->is_table())
        sec->as_table()->erase(std::string(kname));
    }
  }
}

// Checks one present leaf against its spec; normalises integers given for numbers.
void check_leaf(toml::table& parent, const std::string& name, const std::string& path,
                const KeySpec& spec, const Origins& origins) {
  toml::node& node = *parent.get(name);
  const std::string origin = origins.of(path, node);
  const std::string shown = path + " = " + value_text(node);
  switch (spec.kind) {
    case ValueKind::number: {
      if (!node.is_number())
        fail(origin, shown + ": must be " + std::string(kind_name(spec.kind)) + " in " +
                         std::string(spec.unit));
      const double x = *node.value<double>();
      if (!spec.range.contains(x))
        fail(origin, shown + " is out of range: allowed " + spec.range.describe() + " " +
                         std::string(spec.unit) + " (" + std::string(spec.help) + ")");
      if (node.is_integer()) parent.insert_or_assign(name, x);
      break;
    }
    case ValueKind::integer: {
      if (!node.is_integer())
        fail(origin, shown + ": must be " + std::string(kind_name(spec.kind)));
      const double x = static_cast<double>(*node.value<std::int64_t>());
      if (!spec.range.contains(x))
        fail(origin, shown + " is out of range: allowed " + spec.range.describe() + " (" +
                         std::string(spec.help) + ")");
      break;
    }
    case ValueKind::number_list: {
      const toml::array* a = node.as_array();
      if (!a)
        fail(origin, shown + ": must be " + std::string(kind_name(spec.kind)) + " in " +
                         std::string(spec.unit));
      toml::array normalised;
      for (const toml::node& e : *a) {
        if (!e.is_number())
          fail(origin, path + ": every element must be a number in " + std::string(spec.unit));
        const double x = *e.value<double>();
        if (!spec.range.contains(x)) {
          std::ostringstream v;
          v << std::setprecision(12) << x;
          fail(origin, path + " element " + v.str() + " is out of range: allowed " +
                           spec.range.describe() + " " + std::string(spec.unit) + " (" +
                           std::string(spec.help) + ")");
        }
        normalised.push_back(x);
      }
      parent.insert_or_assign(name, std::move(normalised));
      break;
    }
    case ValueKind::boolean:
      if (!node.is_boolean())
        fail(origin, shown + ": must be " + std::string(kind_name(spec.kind)));
      break;
    case ValueKind::string: {
      if (!node.is_string()) fail(origin, shown + ": must be " + std::string(kind_name(spec.kind)));
      const std::string v = *node.value<std::string>();
      if (!spec.choices.empty() &&
          std::find(spec.choices.begin(), spec.choices.end(), v) == spec.choices.end()) {
        std::string allowed;
        for (auto c : spec.choices)
          allowed += (allowed.empty() ? "\"" : ", \"") + std::string(c) + "\"";
        fail(origin, shown + " is not allowed: choose one of " + allowed);
      }
      break;
    }
  }
}

void check_table(toml::table& table, const std::string& prefix, const Origins& origins) {
  std::vector<std::string> names;
  for (auto&& [k, v] : table) names.emplace_back(k.str());
  for (const std::string& name : names) {
    toml::node& node = *table.get(name);
    const std::string path = prefix.empty() ? name : prefix + "." + name;
    const KeySpec* key = find_key(path);
    const SectionSpec* section = find_section(path);
    if (node.is_table()) {
      if (!section) {
        if (key) fail(origins.of(path, node), "'" + path + "' is a key, not a table");
        fail(origins.of(path, node), "unknown section [" + path + "]" + suggestion(path));
      }
      check_table(*node.as_table(), path, origins);
    } else {
      if (!key) {
        if (section) fail(origins.of(path, node), "'" + path + "' must be a table [" + path + "]");
        const std::string known = keys_of_section(prefix);
        fail(origins.of(path, node),
             "unknown key '" + path + "'" + suggestion(path) +
                 (known.empty() ? "" : "; keys of [" + prefix + "]: " + known));
      }
      check_leaf(table, name, path, *key, origins);
    }
  }
}

toml::node* get_path(toml::table& root, std::string_view dotted) {
  return root.at_path(dotted).node();
}

bool condition_holds(toml::table& root, const KeyCondition& c) {
  if (c.selector.empty()) return true;
  const toml::node* sel = get_path(root, c.selector);
  if (!sel) return false;
  const std::string v = *sel->value<std::string>();
  return std::find(c.values.begin(), c.values.end(), v) != c.values.end();
}

void resolve(toml::table& root, const Origins& origins) {
  check_table(root, "", origins);
  // Implicit sections always exist; a section's parent exists when it does.
  for (const SectionSpec& s : scene_sections())
    if (s.implicit) ensure_table(root, s.path, origins.source());
  // Defaults, selectors (unconditional keys) first so that conditions can be evaluated.
  for (int pass = 0; pass < 2; ++pass) {
    for (const KeySpec& k : scene_keys()) {
      if ((pass == 0) != k.only_if.selector.empty()) continue;
      const auto [section, name] = split_last(k.path);
      toml::node* sec = get_path(root, section);
      if (!sec) continue;  // optional section not written: its keys do not exist
      const toml::node* present = get_path(root, k.path);
      const bool applies = condition_holds(root, k.only_if);
      if (present && !applies) {
        std::string values;
        for (auto v : k.only_if.values)
          values += (values.empty() ? "\"" : "\" or \"") + std::string(v);
        fail(origins.of(std::string(k.path), *present),
             std::string(k.path) + " applies only when " + std::string(k.only_if.selector) + " = " +
                 values + "\" (here \"" +
                 *get_path(root, k.only_if.selector)->value<std::string>() + "\"); remove it");
      }
      if (present || !applies || k.derived) continue;
      if (k.default_toml.empty())
        fail(origins.source(), "missing key '" + std::string(k.path) + "' (" + std::string(k.help) +
                                   "; allowed " + k.range.describe() + " " + std::string(k.unit) +
                                   ")");
      toml::table parsed = toml::parse("v = " + std::string(k.default_toml));
      sec->as_table()->insert_or_assign(std::string(name), *parsed.get("v"));
      if (k.kind == ValueKind::number_list) {
        toml::array normalised;
        for (const toml::node& e : *parsed.get("v")->as_array())
          normalised.push_back(*e.value<double>());
        sec->as_table()->insert_or_assign(std::string(name), std::move(normalised));
      }
      if (k.kind == ValueKind::number && parsed.get("v")->is_integer())
        sec->as_table()->insert_or_assign(std::string(name), *parsed.get("v")->value<double>());
    }
  }
}

}  // namespace

void check_number(std::string_view key, double value, std::string_view origin) {
  const KeySpec* spec = find_key(key);
  if (!spec) fail(std::string(origin), "unknown key '" + std::string(key) + "'" + suggestion(key));
  if (spec->kind != ValueKind::number)
    fail(std::string(origin), std::string(key) + " is not a number key");
  if (!spec->range.contains(value)) {
    std::ostringstream v;
    v << std::setprecision(12) << value;
    fail(std::string(origin), std::string(key) + " = " + v.str() + " is out of range: allowed " +
                                  spec->range.describe() + " " + std::string(spec->unit));
  }
}

Scene Scene::from_string(std::string_view text, std::string source_name,
                         const std::vector<std::string>& overrides) {
  toml::table table;
  try {
    table = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw InputError(source_name + ":" + std::to_string(where.line) + ":" +
                     std::to_string(where.column) +
                     ": malformed TOML: " + std::string(e.description()));
  }
  Origins origins(source_name);
  for (const std::string& arg : overrides) apply_override(table, arg, origins);
  resolve(table, origins);
  return Scene(std::move(table), std::move(source_name));
}

Scene Scene::from_file(const std::filesystem::path& path,
                       const std::vector<std::string>& overrides) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(path.string() + ": cannot open scene file");
  std::string text;
  char buf[65536];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  std::fclose(f);
  return from_string(text, path.string(), overrides);
}

Scene Scene::builtin_seed(const std::vector<std::string>& overrides) {
  return from_string(kBuiltinSeedScene, "<built-in seed scene>", overrides);
}

Scene Scene::builtin_seed_dem(const std::vector<std::string>& overrides) {
  return from_string(kBuiltinSeedDemScene, "<built-in CFD-DEM seed scene>", overrides);
}

std::string_view Scene::builtin_seed_dem_text() { return kBuiltinSeedDemScene; }

const toml::node& Scene::leaf(std::string_view key) const {
  const toml::node* n = table_.at_path(key).node();
  if (!n)
    throw std::logic_error("scene key '" + std::string(key) + "' is absent (a bug: check has())");
  return *n;
}

double Scene::number(std::string_view key) const { return *leaf(key).value<double>(); }
std::int64_t Scene::integer(std::string_view key) const { return *leaf(key).value<std::int64_t>(); }
bool Scene::boolean(std::string_view key) const { return *leaf(key).value<bool>(); }
std::string Scene::string(std::string_view key) const { return *leaf(key).value<std::string>(); }
std::vector<double> Scene::numbers(std::string_view key) const {
  std::vector<double> out;
  for (const toml::node& e : *leaf(key).as_array()) out.push_back(*e.value<double>());
  return out;
}
bool Scene::has(std::string_view key) const { return table_.at_path(key).node() != nullptr; }
bool Scene::has_section(std::string_view s) const {
  const toml::node* n = table_.at_path(s).node();
  return n && n->is_table();
}

std::string Scene::to_toml() const {
  std::ostringstream s;
  s << toml::toml_formatter(table_);
  return s.str();
}

nlohmann::json Scene::to_json() const {
  std::ostringstream s;
  s << toml::json_formatter(table_);
  return nlohmann::json::parse(s.str());
}

std::string Scene::hash() const { return fnv1a_hex(to_toml()); }

void add_scene_keys(nlohmann::json& j, const std::string& command, const Scene& scene) {
  j["command"] = command;
  j["scene_source"] = scene.source();
  j["scene_hash"] = scene.hash();
  j["scene"] = scene.to_json();
}

}  // namespace voidwave
