#include "accel/intersector.h"

#include <stdexcept>

namespace lumina {

IntersectorKind parseIntersectorKind(const std::string& name) {
  if (name == "embree") return IntersectorKind::Embree;
  if (name == "reference" || name == "reference-double") return IntersectorKind::Reference;
  if (name == "reference-float") return IntersectorKind::ReferenceFloat;
  throw std::invalid_argument("unknown intersector \"" + name + "\" (embree, reference, reference-float)");
}

const char* intersectorName(IntersectorKind kind) {
  switch (kind) {
    case IntersectorKind::Embree:
      return "embree";
    case IntersectorKind::Reference:
      return "reference";
    case IntersectorKind::ReferenceFloat:
      return "reference-float";
  }
  return "?";
}

AccelOptions::Quality parseBuildQuality(const std::string& name) {
  for (AccelOptions::Quality q : {AccelOptions::Quality::Low, AccelOptions::Quality::Medium,
                                  AccelOptions::Quality::High, AccelOptions::Quality::Auto})
    if (name == buildQualityName(q)) return q;
  throw std::invalid_argument("unknown BVH quality \"" + name + "\" (auto, low, medium, high)");
}

const char* buildQualityName(AccelOptions::Quality quality) {
  switch (quality) {
    case AccelOptions::Quality::Low:
      return "low";
    case AccelOptions::Quality::Medium:
      return "medium";
    case AccelOptions::Quality::High:
      return "high";
    case AccelOptions::Quality::Auto:
      return "auto";
  }
  return "?";
}

}  // namespace lumina
