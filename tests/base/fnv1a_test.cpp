// The one hash of lookat's fingerprints is the standard FNV-1a-64.
#include "base/fnv1a.h"

#include <gtest/gtest.h>

#include <string>
#include <string_view>

namespace lookat::base {
namespace {

std::string fnv1a(std::string_view text) {
  Fnv1a hash;
  hash.mix(text);
  return hash.text();
}

TEST(Fnv1a, MatchesTheStandardTestVectors) {
  // The reference values of FNV-1a-64 (Fowler, Noll, Vo; as `fnv1a64` tools print them).
  EXPECT_EQ(fnv1a(""), "cbf29ce484222325");
  EXPECT_EQ(fnv1a("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(fnv1a("foobar"), "85944171f73967e8");
  // Fed in pieces, the same value.
  Fnv1a pieces;
  pieces.mix(std::string_view("foo"));
  pieces.mix(std::string_view("bar"));
  EXPECT_EQ(pieces.text(), "85944171f73967e8");
  EXPECT_EQ(Fnv1a::hex(0x1f), "000000000000001f");
  // The legacy basis gives other values (what format-1 files carry).
  Fnv1a legacy(kLegacyFnv1aOffsetBasis);
  legacy.mix(std::string_view("a"));
  EXPECT_NE(legacy.text(), "af63dc4c8601ec8c");
}

}  // namespace
}  // namespace lookat::base
