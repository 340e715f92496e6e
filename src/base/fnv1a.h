// FNV-1a, 64 bit (Fowler, Noll, Vo; the standard offset basis and prime), the
// one hash of lookat's fingerprints: a dataset's content, an exported
// policy's weights, a robot model. Any standard FNV-1a-64 tool agrees with it.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace lookat::base {

inline constexpr std::uint64_t kFnv1aOffsetBasis = 14695981039346656037ULL;
inline constexpr std::uint64_t kFnv1aPrime = 1099511628211ULL;

/// An FNV-1a-64 hash fed piece by piece: mixing bytes in one call or in
/// several gives the same value.
class Fnv1a {
 public:
  /// `basis`: the standard offset basis; only files of older formats were
  /// written with another (kLegacyFnv1aOffsetBasis).
  explicit constexpr Fnv1a(std::uint64_t basis = kFnv1aOffsetBasis) : hash_(basis) {}
  constexpr void mix(std::span<const unsigned char> bytes) {
    for (unsigned char b : bytes) hash_ = (hash_ ^ b) * kFnv1aPrime;
  }
  void mix(std::string_view bytes) {
    mix(std::span(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()));
  }
  /// The bytes of trivially copyable values as they lie in memory (doubles:
  /// their IEEE-754 bytes, little-endian on every machine lookat runs on).
  template <typename T>
  void mix_values(std::span<const T> values) {
    mix(std::span(reinterpret_cast<const unsigned char*>(values.data()), values.size_bytes()));
  }
  constexpr std::uint64_t value() const { return hash_; }
  /// 16 lower-case hex digits.
  std::string text() const { return hex(hash_); }
  static std::string hex(std::uint64_t value) {
    static constexpr char kDigits[] = "0123456789abcdef";
    std::string s(16, '0');
    for (int i = 15; i >= 0; --i, value >>= 4) s[static_cast<size_t>(i)] = kDigits[value & 0xf];
    return s;
  }

 private:
  std::uint64_t hash_;
};

/// The offset basis lookat used before format versions named the hash (one
/// digit short of the standard one): what datasets fingerprints of run.json
/// files without "fingerprint_version" and exported policies of format 1 carry.
inline constexpr std::uint64_t kLegacyFnv1aOffsetBasis = 1469598103934665603ULL;

}  // namespace lookat::base
