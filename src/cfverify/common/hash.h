#pragma once

// A stable 64-bit hash of bytes (FNV-1a), for seeds and fingerprints that must be the same on
// every machine and standard library (never std::hash: it differs between libraries).

#include <cstdint>
#include <string_view>

namespace cfverify {

class Fnv1aHash {
 public:
  // Mixes in the bytes as they are.
  void AddBytes(std::string_view bytes) {
    for (const unsigned char c : bytes) AddByte(c);
  }
  // Mixes in one byte.
  void AddByte(unsigned char c) {
    h_ ^= c;
    h_ *= kPrime;
  }
  std::uint64_t value() const { return h_; }

 private:
  static constexpr std::uint64_t kPrime = 0x100000001b3ULL;
  std::uint64_t h_ = 0xcbf29ce484222325ULL;  // the offset basis
};

}  // namespace cfverify
