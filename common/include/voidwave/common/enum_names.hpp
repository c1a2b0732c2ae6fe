#pragma once
// The names of an enum's values, written once per enum as a table that both directions read
// (issue 20: one helper for the name <-> enum converters instead of a switch and an if-chain
// per enum). Usage:
//
//   inline constexpr EnumNames<Scheme, 3> kSchemeNames{{
//       {Scheme::muscl, "muscl"}, {Scheme::central2, "central2"}, {Scheme::central4, "central4"}}};
//   name_of(kSchemeNames, Scheme::muscl)     -> "muscl"
//   value_of(kSchemeNames, "central4")       -> Scheme::central4 (std::nullopt if unknown)
#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace voidwave {

template <class E>
struct EnumName {
  E value;
  std::string_view name;
};

template <class E, std::size_t N>
using EnumNames = std::array<EnumName<E>, N>;

template <class E, std::size_t N>
constexpr std::string_view name_of(const EnumNames<E, N>& names, E value) {
  for (const EnumName<E>& n : names)
    if (n.value == value) return n.name;
  return "?";
}

template <class E, std::size_t N>
constexpr std::optional<E> value_of(const EnumNames<E, N>& names, std::string_view name) {
  for (const EnumName<E>& n : names)
    if (n.name == name) return n.value;
  return std::nullopt;
}

}  // namespace voidwave
