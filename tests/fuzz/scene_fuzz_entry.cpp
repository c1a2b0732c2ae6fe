#include "scene_fuzz_entry.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "voidwave/common/error.hpp"
#include "voidwave/common/scene.hpp"

namespace voidwave {

int fuzz_scene_input(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  std::size_t cut = input.find('\0');
  const std::string_view toml_text = input.substr(0, cut);
  std::vector<std::string> overrides;
  while (cut != std::string_view::npos) {
    const std::size_t next = input.find('\0', cut + 1);
    overrides.emplace_back(
        input.substr(cut + 1, next == std::string_view::npos ? next : next - cut - 1));
    cut = next;
  }
  try {
    const Scene scene = Scene::from_string(toml_text, "fuzz.toml", overrides);
    const std::string resolved = scene.to_toml();
    const Scene again = Scene::from_string(resolved, "resolved.toml");
    if (again.hash() != scene.hash())
      throw std::logic_error("the resolved scene does not read back to itself:\n" + resolved +
                             "\n---\n" + again.to_toml());
    (void)scene.to_json().dump();
    // Every present key reads with its accessor and holds an allowed value (modules read
    // scenes without checking again).
    for (const KeySpec& k : scene_keys()) {
      if (!scene.has(k.path)) continue;
      switch (k.kind) {
        case ValueKind::number:
          if (!k.range.contains(scene.number(k.path)))
            throw std::logic_error(std::string(k.path) + " out of range after reading");
          break;
        case ValueKind::integer:
          if (!k.range.contains(static_cast<double>(scene.integer(k.path))))
            throw std::logic_error(std::string(k.path) + " out of range after reading");
          break;
        case ValueKind::boolean:
          (void)scene.boolean(k.path);
          break;
        case ValueKind::string:
          (void)scene.string(k.path);
          break;
        case ValueKind::number_list:
          for (double x : scene.numbers(k.path))
            if (!k.range.contains(x))
              throw std::logic_error(std::string(k.path) + " element out of range");
          break;
      }
    }
    return 1;
  } catch (const InputError&) {
    return 0;
  }
}

}  // namespace voidwave
