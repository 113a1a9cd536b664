// Deterministic random numbers and hemisphere sampling shared by the renderers: the same
// pixel or texel draws the same numbers on any thread count (bit-identical results).
#pragma once

#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

#include "relume/brdf.h"

namespace relume {

class SampleSequence {
 public:
  SampleSequence(uint64_t seed, uint64_t stream)
      : state_(seed * 0x9E3779B97F4A7C15ull + stream * 0xD1B54A32D192ED03ull) {
    Next();
  }
  float Uniform() { return float(Next() >> 40) * (1.0f / 16777216.0f); }

 private:
  uint64_t Next() {  // splitmix64
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  uint64_t state_;
};

// Cosine-distributed direction around n (pdf = cos / pi).
inline glm::vec3 SampleCosineHemisphere(const glm::vec3& n, float u1, float u2) {
  glm::vec3 t, b;
  OrthonormalBasis(n, &t, &b);
  const float r = std::sqrt(u1), phi = 2.0f * float(kPi) * u2;
  return r * std::cos(phi) * t + r * std::sin(phi) * b + std::sqrt(std::max(0.0f, 1 - u1)) * n;
}

}  // namespace relume
