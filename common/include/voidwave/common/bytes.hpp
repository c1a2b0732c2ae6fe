#pragma once
// Native-endian byte streams for the checkpoints (the DEM's, the CFD-DEM fluid state it
// carries, the twofluid run's): trivially copyable values, arrays and strings with a uint64
// length before them. The file formats (and their checks of byte order and checksums) are
// their owners'; these only write and read the fields.
#include <cstdint>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

namespace voidwave {

class ByteWriter {
 public:
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    raw(&v, sizeof(T));
  }
  // A std::vector or an Eigen vector of trivially copyable values: its length, its values.
  template <class V>
  void array(const V& v) {
    value(static_cast<std::uint64_t>(v.size()));
    raw(v.data(), sizeof(*v.data()) * static_cast<std::size_t>(v.size()));
  }
  void text(std::string_view s) {
    value(static_cast<std::uint64_t>(s.size()));
    raw(s.data(), s.size());
  }
  void raw(const void* p, std::size_t n) { bytes_.append(static_cast<const char*>(p), n); }
  const std::string& bytes() const { return bytes_; }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

// Reads what a ByteWriter wrote. Every shortfall calls `fail` with what is wrong
// ("truncated", "an array of 7 values where 5 are expected", ...); it must throw (each
// owner names its file and throws its own error type).
class ByteReader {
 public:
  using Fail = std::function<void(const std::string& what)>;
  ByteReader(std::string_view bytes, Fail fail) : bytes_(bytes), fail_(std::move(fail)) {}

  template <class T>
  T value() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    take(&v, sizeof(T));
    return v;
  }
  // An array of exactly `expected` values (V: std::vector or Eigen vector).
  template <class V>
  V array(std::uint64_t expected) {
    const auto n = value<std::uint64_t>();
    if (n != expected)
      failed("an array of " + std::to_string(n) + " values where " + std::to_string(expected) +
             " are expected");
    return values<V>(n);
  }
  // An array of any length the rest of the stream holds.
  template <class V>
  V array_any() {
    const auto n = value<std::uint64_t>();
    if (n > remaining() / sizeof(typename V::value_type))
      failed("an array of " + std::to_string(n) + " values, longer than the rest of the file");
    return values<V>(n);
  }
  std::string text() {
    const auto n = value<std::uint64_t>();
    if (n > remaining()) failed("a string longer than the rest of the file");
    std::string s(bytes_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  void take(void* out, std::size_t n) {
    if (n > remaining()) failed("truncated");
    if (n > 0) std::memcpy(out, bytes_.data() + pos_, n);  // out may be null when n = 0
    pos_ += n;
  }
  bool at_end() const { return pos_ == bytes_.size(); }
  std::size_t remaining() const { return bytes_.size() - pos_; }
  std::size_t position() const { return pos_; }

 private:
  template <class V>
  V values(std::uint64_t n) {
    if (n > remaining() / sizeof(typename V::value_type)) failed("truncated");
    V v(static_cast<std::int64_t>(n));  // std::vector or Eigen's Index
    take(v.data(), sizeof(typename V::value_type) * n);
    return v;
  }
  [[noreturn]] void failed(const std::string& what) const {
    fail_(what);
    throw std::logic_error("ByteReader: its fail function returned on \"" + what + "\"");
  }

  std::string_view bytes_;
  std::size_t pos_ = 0;
  Fail fail_;
};

}  // namespace voidwave
