#include "render/emitters.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

namespace lumina {

namespace {

float luminance(const Color& c) {
  return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
}

}  // namespace

Emitters::Emitters(const Scene& scene) {
  if (!scene.hasEmitters()) return;
  double power = 0;
  std::vector<double> powers;
  for (const Mesh& mesh : scene.meshes) {
    for (size_t t = 0; t < mesh.triangleCount(); ++t) {
      const Material& m = scene.materials[mesh.materialOf(t)];
      if (!m.emits()) continue;
      const uint32_t* idx = &mesh.indices[3 * t];
      Triangle tri;
      tri.p0 = mesh.positions[idx[0]];
      tri.e1 = mesh.positions[idx[1]] - tri.p0;
      tri.e2 = mesh.positions[idx[2]] - tri.p0;
      const Vec3d c = cross(Vec3d(tri.e1), Vec3d(tri.e2));
      const double len = length(c);
      if (!(len > 0)) continue;
      tri.n = Vec3f(c * (1.0 / len));
      tri.area = float(0.5 * len);
      tri.radiance = m.emission;
      // A colour with zero luminance (pure blue at 0.07, say) still emits: weight it
      // by its largest component instead.
      const double weight = tri.area * std::max(luminance(m.emission), 1e-3f * maxComponent(m.emission));
      tris_.push_back(tri);
      powers.push_back(weight);
      power += weight;
      area_ += tri.area;
    }
  }
  double sum = 0;
  for (size_t i = 0; i < tris_.size(); ++i) {
    sum += powers[i];
    cdf_.push_back(sum / power);
    pdf_.push_back(float(powers[i] / power / tris_[i].area));
  }
  if (!cdf_.empty()) cdf_.back() = 1.0;
}

void Emitters::sample(float u0, float u1, float u2, EmitterPoint& out) const {
  const size_t i =
      std::min(size_t(std::upper_bound(cdf_.begin(), cdf_.end(), double(u0)) - cdf_.begin()), tris_.size() - 1);
  const Triangle& t = tris_[i];
  // Uniform over the triangle: b1 = 1 - sqrt(u1), b2 = u2 sqrt(u1) (pbrt's mapping).
  const float r = std::sqrt(u1);
  const float b1 = r * (1.f - u2), b2 = r * u2;
  out.p = t.p0 + t.e1 * b1 + t.e2 * b2;
  out.n = t.n;
  out.radiance = t.radiance;
  out.pdfArea = pdf_[i];
}

EmitterPattern::EmitterPattern(int n) : n_(std::max(1, n)) {
  for (uint32_t candidate : {1u, 7919u, 104729u, 1299709u, 15485863u, 32452843u, 49979687u, 67867967u})
    if (std::gcd(candidate % uint32_t(n_), uint32_t(n_)) == 1) multipliers_.push_back(candidate % uint32_t(n_));
  if (multipliers_.empty()) multipliers_.push_back(1);
}

void EmitterPattern::uniforms(uint32_t seed, uint32_t k, float out[3]) const {
  const uint32_t n = uint32_t(n_);
  // Per point: the two permutations.
  uint32_t point = mixBits(seed + 0x9e3779b9u);
  uint32_t perm[2][2];
  for (auto& ab : perm) {
    point = mixBits(point + 0x632be59bu);
    ab[0] = multipliers_[point % multipliers_.size()];
    point = mixBits(point + 0x632be59bu);
    ab[1] = point % n;
  }
  // Per sample: the jitter inside each stratum.
  uint32_t h = mixBits(point ^ mixBits(k + 0x85ebca6bu));
  float jitter[3];
  for (float& j : jitter) {
    h = mixBits(h + 0x9e3779b9u);
    j = float(h >> 8) * (1.f / 16777216.f);
  }
  const uint32_t strata[3] = {k % n, uint32_t((uint64_t(k) * perm[0][0] + perm[0][1]) % n),
                              uint32_t((uint64_t(k) * perm[1][0] + perm[1][1]) % n)};
  for (int i = 0; i < 3; ++i)
    out[i] = std::min((float(strata[i]) + jitter[i]) / float(n), 0x1.fffffep-1f);  // < 1 after rounding
}

}  // namespace lumina
