#pragma once
// Run-time switches turned into template arguments once, outside the loops they steer
// (STYLE.md habit 2): dispatch_flags(f, a, b, c) calls f.template operator()<A, B, C>() with
// A = a, B = b, C = c, so that a lambda `[&]<bool kA, bool kB, bool kC>() { ... }` sees
// them as constants (`if constexpr`). 2^n instantiations for n switches: keep n small.
#include <utility>

namespace voidwave {

template <bool... kFlags, class F>
void dispatch_flags(F&& f) {
  f.template operator()<kFlags...>();
}

template <bool... kFlags, class F, class... Rest>
void dispatch_flags(F&& f, bool first, Rest... rest) {
  if (first) {
    dispatch_flags<kFlags..., true>(std::forward<F>(f), rest...);
  } else {
    dispatch_flags<kFlags..., false>(std::forward<F>(f), rest...);
  }
}

}  // namespace voidwave
