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

// Low-discrepancy 2D points: the R2 Kronecker sequence (Roberts 2018) under a random
// rotation. Consecutive points fill the square evenly, so a pixel's or texel's light samples
// converge far faster than independent random ones, at the same cost.
class Kronecker2D {
 public:
  Kronecker2D(float rotation_u, float rotation_v) : u_(rotation_u), v_(rotation_v) {}
  glm::vec2 Next() {
    u_ += 0.7548776662466927;
    v_ += 0.5698402909980532;
    u_ -= std::floor(u_);
    v_ -= std::floor(v_);
    return {float(u_), float(v_)};
  }

 private:
  double u_, v_;
};

// One sequence per sampling strategy of a multiple-importance-sampled estimate.
struct LightSamplers {
  Kronecker2D light;
  Kronecker2D brdf;
  explicit LightSamplers(SampleSequence* rng)
      : light(rng->Uniform(), rng->Uniform()), brdf(rng->Uniform(), rng->Uniform()) {}
};

// Cosine-distributed direction around n (pdf = cos / pi).
inline glm::vec3 SampleCosineHemisphere(const glm::vec3& n, float u1, float u2) {
  glm::vec3 t, b;
  OrthonormalBasis(n, &t, &b);
  const float r = std::sqrt(u1), phi = 2.0f * float(kPi) * u2;
  return r * std::cos(phi) * t + r * std::sin(phi) * b + std::sqrt(std::max(0.0f, 1 - u1)) * n;
}

}  // namespace relume
