#pragma once
// What `voidwave --version` prints: the project version (CMakeLists.txt) and the source
// tree's git revision at build time (`git describe --always --dirty`; "unknown" when built
// without git), regenerated at every build.
#include <string_view>

namespace voidwave {
std::string_view version();       // "0.1.0"
std::string_view git_revision();  // "259a6bf-dirty", or "unknown"
}  // namespace voidwave
