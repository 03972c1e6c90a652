#pragma once
// Pseudo-random numbers: xoshiro256++ (Blackman & Vigna, 2018), seeded by SplitMix64, with
// independent streams made by the generator's jump (2^128 steps apart). Each error term of
// each axis owns a fixed stream number, so changing one term leaves every other term's
// draws unchanged.
#include <array>
#include <cstdint>

namespace vimu::firmware {

class SplitMix64 {
 public:
  explicit constexpr SplitMix64(std::uint64_t seed) : state_(seed) {}
  constexpr std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31U);
  }

 private:
  std::uint64_t state_;
};

class Xoshiro256 {
 public:
  constexpr Xoshiro256() = default;
  explicit constexpr Xoshiro256(std::uint64_t seed) {
    SplitMix64 mix(seed);
    for (auto& word : state_) word = mix.next();
  }
  constexpr std::uint64_t next() {
    const std::uint64_t result = rotate_left(state_[0] + state_[3], 23) + state_[0];
    const std::uint64_t t = state_[1] << 17U;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotate_left(state_[3], 45);
    return result;
  }
  // Equivalent to 2^128 calls of next().
  constexpr void jump() {
    constexpr std::uint64_t kJump[] = {0x180EC6D33CFD0ABAULL, 0xD5A61266F0C9392CULL, 0xA9582618E03FC9AAULL, 0x39ABDC4529B1661CULL};
    std::array<std::uint64_t, 4> jumped{};
    for (std::uint64_t word : kJump) {
      for (unsigned bit = 0; bit < 64; ++bit) {
        if ((word >> bit) & 1U) {
          for (std::size_t i = 0; i < 4; ++i) jumped[i] ^= state_[i];
        }
        next();
      }
    }
    state_ = jumped;
  }
  constexpr const std::array<std::uint64_t, 4>& state() const { return state_; }

 private:
  static constexpr std::uint64_t rotate_left(std::uint64_t x, unsigned k) { return (x << k) | (x >> (64U - k)); }
  std::array<std::uint64_t, 4> state_{};
};

}  // namespace vimu::firmware
