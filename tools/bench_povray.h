#pragma once
// tools/bench: the same Whitted scene written for POV-Ray 3.7, so that the two renderers
// can be timed side by side on one frame. The mapping of Lumina's model onto POV-Ray's:
//
//   Lumina                                   POV-Ray
//   camera fov (vertical), aspect            angle (horizontal) = 2 atan(tan(fov/2) aspect)
//   right-handed world                       left-handed: every z is negated
//   ambient_m * scene ambient                pigment kd, finish ambient ka/kd, ambient_light
//   kd max(0, n.l)                           diffuse 1 (brilliance 1) on pigment kd
//   ks max(0, n.h)^shininess (Blinn)         specular mean(ks), roughness 1/shininess
//   reflect kr (constant)                    reflection kr
//   transmit kt, ior                         pigment transmit kt, interior ior
//   max_depth D                              max_trace_level D + 1 (POV counts the camera ray)
//   branch cutoff 1e-4                       adc_bailout 1e-4
//   point light colour * intensity           light_source colour, no fade
//
// One difference stays: POV-Ray's shadow rays pass through transmitting objects (the
// glass sphere's shadow is lighter there), Lumina's hard shadows do not.
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "scene/scene.h"

namespace lumina::bench {

// Why a scene cannot be matched in POV-Ray ("" when it can).
inline std::string povUnsupported(const Scene& s) {
  if (!s.instances.empty()) return "instances";
  for (const Light& l : s.lights) {
    if (l.type != LightType::Point) return "a directional light";
    if (l.falloff.x != 1.f || l.falloff.y != 0.f || l.falloff.z != 0.f) return "light falloff";
  }
  return "";
}

inline std::string povVec(const Vec3d& v) {
  std::ostringstream o;
  o.precision(9);
  o << "<" << v.x << "," << v.y << "," << -v.z << ">";  // left-handed
  return o.str();
}

inline std::string povColor(const Color& c) {
  std::ostringstream o;
  o.precision(9);
  o << "rgb <" << c.x << "," << c.y << "," << c.z << ">";
  return o.str();
}

inline std::string povTexture(const Material& m) {
  std::ostringstream o;
  o.precision(9);
  const auto ratio = [](float a, float d) { return d > 0.f ? a / d : 0.f; };
  o << "texture { pigment { rgbt <" << m.diffuse.x << "," << m.diffuse.y << "," << m.diffuse.z << "," << m.transmit
    << "> } finish { ambient rgb <" << ratio(m.ambient.x, m.diffuse.x) << "," << ratio(m.ambient.y, m.diffuse.y) << ","
    << ratio(m.ambient.z, m.diffuse.z) << "> diffuse 1 specular " << (m.specular.x + m.specular.y + m.specular.z) / 3
    << " roughness " << (m.shininess > 0 ? 1.0 / m.shininess : 1.0) << " reflection { " << m.reflect << " } } }";
  if (m.transmit > 0.f) o << " interior { ior " << m.ior << " }";
  return o.str();
}

// Writes `s` (loaded by Lumina, in render space) as a POV-Ray 3.7 scene.
inline void writePovScene(const Scene& s, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out.precision(9);
  const Camera& c = s.camera;
  const double aspect = double(c.width) / double(c.height);
  const double angle = 2 * std::atan(std::tan(c.fovDegrees * M_PI / 360) * aspect) * 180 / M_PI;
  out << "#version 3.7;\nglobal_settings { assumed_gamma 1.0 ambient_light " << povColor(s.ambient)
      << " max_trace_level " << s.render.maxDepth + 1 << " adc_bailout 0.0001 }\n"
      << "background { " << povColor(s.render.background) << " }\n"
      << "camera { perspective location " << povVec(Vec3d(c.position) + s.origin) << " sky " << povVec(Vec3d(c.up))
      << " up y right x*" << aspect << " angle " << angle << " look_at " << povVec(Vec3d(c.lookAt) + s.origin)
      << " }\n";
  for (const Light& l : s.lights)
    out << "light_source { " << povVec(Vec3d(l.position) + s.origin) << " color " << povColor(l.radiance()) << " }\n";
  for (const Sphere& sp : s.spheres)
    out << "sphere { " << povVec(Vec3d(sp.center) + s.origin) << ", " << sp.radius << " "
        << povTexture(s.materials[sp.material]) << " }\n";
  for (const Mesh& m : s.meshes) {
    if (!m.triangleMaterials.empty()) throw std::runtime_error("per-triangle materials are not written for POV-Ray");
    out << "mesh2 {\n vertex_vectors { " << m.positions.size();
    for (const Vec3f& p : m.positions) out << ",\n  " << povVec(Vec3d(p) + s.origin);
    if (!m.normals.empty()) {
      out << " }\n normal_vectors { " << m.normals.size();
      for (const Vec3f& n : m.normals) out << ",\n  " << povVec(Vec3d(n));
    }
    out << " }\n face_indices { " << m.triangleCount();
    for (size_t t = 0; t < m.triangleCount(); ++t)
      out << ",\n  <" << m.indices[3 * t] << "," << m.indices[3 * t + 1] << "," << m.indices[3 * t + 2] << ">";
    out << " }\n " << povTexture(s.materials[m.material]) << "\n}\n";
  }
  if (!out) throw std::runtime_error("cannot write " + path);
}

// POV-Ray's own "Trace Time: ... (X seconds)" from its statistics; -1 if absent.
inline double povTraceSeconds(const std::string& output) {
  const size_t at = output.find("Trace Time:");
  if (at == std::string::npos) return -1;
  const size_t open = output.find('(', at);
  return open == std::string::npos ? -1 : std::stod(output.substr(open + 1));
}

}  // namespace lumina::bench
