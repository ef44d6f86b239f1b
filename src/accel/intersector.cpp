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

}  // namespace lumina
