// Rng: a small, seeded, platform-independent random number generator (xoshiro256** seeded by
// SplitMix64). std::normal_distribution is implementation-defined, so runs would not reproduce
// across standard libraries; this one gives the same stream everywhere for a seed.
//
// Thread-safety: none; give each thread (or each env, each network) its own Rng, e.g. by Split().
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace dfc {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    std::uint64_t x = seed;
    for (auto& s : state_) s = SplitMix64(x);
  }

  // Uniform 64-bit integer.
  std::uint64_t Next() {
    const std::uint64_t result = Rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = Rotl(state_[3], 45);
    return result;
  }

  // Uniform in [0, 1) with 53 random bits.
  double UniformDouble() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * UniformDouble(); }
  // Standard normal (Box-Muller; the second value of each pair is kept for the next call).
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = UniformDouble();
    while (u1 <= 0.0) u1 = UniformDouble();
    const double u2 = UniformDouble();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double theta = 2.0 * M_PI * u2;
    spare_ = r * std::sin(theta);
    has_spare_ = true;
    return r * std::cos(theta);
  }
  // An independent generator derived from this one's stream.
  Rng Split() { return Rng(Next()); }

  // The whole state as 6 words (for checkpoints: a resumed run continues the same stream).
  static constexpr int kStateWords = 6;
  void SaveState(std::uint64_t out[kStateWords]) const {
    for (int i = 0; i < 4; ++i) out[i] = state_[i];
    std::memcpy(&out[4], &spare_, sizeof(double));
    out[5] = has_spare_ ? 1 : 0;
  }
  void LoadState(const std::uint64_t in[kStateWords]) {
    for (int i = 0; i < 4; ++i) state_[i] = in[i];
    std::memcpy(&spare_, &in[4], sizeof(double));
    has_spare_ = in[5] != 0;
  }

 private:
  static std::uint64_t SplitMix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  std::uint64_t state_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace dfc
