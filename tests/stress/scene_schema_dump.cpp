// Prints the scene schema (common/schema/*.toml, read by common/src/scene_schema.cpp) as one
// JSON object on stdout, for the property-based stress tester (tests/stress/stress_stability.py):
// every section (path, implicit) and every key (path, kind, unit, default as TOML text, derived,
// range with its open ends, choices, the selector condition). Infinite range ends are null.
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "voidwave/common/scene.hpp"

namespace {

nlohmann::json bound(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); }

std::string kind_name(voidwave::ValueKind k) {
  switch (k) {
    case voidwave::ValueKind::number:
      return "number";
    case voidwave::ValueKind::integer:
      return "integer";
    case voidwave::ValueKind::boolean:
      return "boolean";
    case voidwave::ValueKind::string:
      return "string";
    case voidwave::ValueKind::number_list:
      return "number_list";
  }
  return "?";
}

}  // namespace

int main() {
  using namespace voidwave;
  nlohmann::json sections = nlohmann::json::array(), keys = nlohmann::json::array();
  for (const SectionSpec& s : scene_sections())
    sections.push_back({{"path", std::string(s.path)}, {"implicit", s.implicit}});
  for (const KeySpec& k : scene_keys()) {
    nlohmann::json choices = nlohmann::json::array(), values = nlohmann::json::array();
    for (auto c : k.choices) choices.push_back(std::string(c));
    for (auto v : k.only_if.values) values.push_back(std::string(v));
    keys.push_back(
        {{"path", std::string(k.path)},
         {"kind", kind_name(k.kind)},
         {"unit", std::string(k.unit)},
         {"default", std::string(k.default_toml)},
         {"derived", k.derived},
         {"lo", bound(k.range.lo)},
         {"hi", bound(k.range.hi)},
         {"lo_open", k.range.lo_open},
         {"hi_open", k.range.hi_open},
         {"choices", choices},
         {"only_if", {{"selector", std::string(k.only_if.selector)}, {"values", values}}}});
  }
  std::cout << nlohmann::json{{"sections", sections}, {"keys", keys}}.dump(1) << "\n";
  return 0;
}
