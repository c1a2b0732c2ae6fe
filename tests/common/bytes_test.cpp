// The checkpoints' byte streams (common/bytes.hpp): what a ByteWriter writes a ByteReader
// reads back bit for bit, and every shortfall reaches the owner's fail function.
#include "voidwave/common/bytes.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace voidwave {
namespace {

struct Refused : std::runtime_error {
  using std::runtime_error::runtime_error;
};
ByteReader reader(const std::string& bytes) {
  return ByteReader(bytes, [](const std::string& what) { throw Refused(what); });
}
std::string refusal(const std::string& bytes, void (*read)(ByteReader&)) {
  ByteReader r = reader(bytes);
  try {
    read(r);
  } catch (const Refused& e) {
    return e.what();
  }
  return "";
}

TEST(Bytes, RoundTripIsBitwise) {
  ByteWriter w;
  const double tiny = std::numeric_limits<double>::denorm_min();
  w.value(std::uint32_t{7});
  w.value(-0.0);
  w.array(std::vector<double>{1.0 / 3.0, tiny, -2.5});
  w.array(Eigen::VectorXd::LinSpaced(4, 0.0, 1.0).eval());
  w.array(std::vector<std::int32_t>{});
  w.text("it's [closures]");
  ByteReader r = reader(w.bytes());
  EXPECT_EQ(r.value<std::uint32_t>(), 7u);
  const double z = r.value<double>();
  EXPECT_TRUE(z == 0.0 && std::signbit(z));
  EXPECT_EQ(r.array<std::vector<double>>(3), (std::vector<double>{1.0 / 3.0, tiny, -2.5}));
  EXPECT_EQ(r.array<Eigen::VectorXd>(4), Eigen::VectorXd::LinSpaced(4, 0.0, 1.0));
  EXPECT_TRUE(r.array_any<std::vector<std::int32_t>>().empty());
  EXPECT_EQ(r.text(), "it's [closures]");
  EXPECT_TRUE(r.at_end());
  // The layout: a uint64 length before an array's values.
  ByteWriter a;
  a.array(std::vector<double>{1.0, 2.0});
  EXPECT_EQ(a.bytes().size(), 8u + 2 * 8u);
}

TEST(Bytes, ShortfallsReachTheFailFunction) {
  ByteWriter w;
  w.array(std::vector<double>{1.0, 2.0, 3.0});
  const std::string three = w.bytes();
  EXPECT_EQ(refusal(three, [](ByteReader& r) { r.array<std::vector<double>>(2); }),
            "an array of 3 values where 2 are expected");
  EXPECT_EQ(refusal(three.substr(0, three.size() - 1),
                    [](ByteReader& r) { r.array<std::vector<double>>(3); }),
            "truncated");
  EXPECT_EQ(refusal(three.substr(0, 20), [](ByteReader& r) { r.array_any<std::vector<double>>(); }),
            "an array of 3 values, longer than the rest of the file");
  EXPECT_EQ(refusal("abc", [](ByteReader& r) { r.value<double>(); }), "truncated");
  ByteWriter t;
  t.value(std::uint64_t{100});
  EXPECT_EQ(refusal(t.bytes(), [](ByteReader& r) { r.text(); }),
            "a string longer than the rest of the file");
  // A fail function that returns is a programming error, not a silent read.
  ByteReader lax("", [](const std::string&) {});
  EXPECT_THROW(lax.value<double>(), std::logic_error);
}

}  // namespace
}  // namespace voidwave
