#pragma once
// The one place that turns an IntersectorKind into an intersector: the render, the
// speed-vs-error tool and anything else that lets the user choose one call
// withIntersector instead of switching over the kinds themselves.
#include "accel/embree_accel.h"
#include "accel/intersector.h"
#include "accel/reference_accel.h"

namespace lumina {

// Builds the intersector `kind` names over `scene` and calls fn(accel) with it. fn sees
// the concrete type (it is a generic lambda), so the code it runs is compiled for each
// intersector and nothing is dispatched per ray. The reference honours `options`'
// bruteForce and cutout; Embree all of them.
template <class Fn>
void withIntersector(IntersectorKind kind, const Scene& scene, const AccelOptions& options, Fn&& fn) {
  ReferenceOptions ref;
  ref.bruteForce = options.bruteForce;
  ref.cutout = options.cutout;
  switch (kind) {
    case IntersectorKind::Embree: {
      const EmbreeAccel accel(scene, options);
      fn(accel);
      return;
    }
    case IntersectorKind::Reference: {
      const ReferenceAccel<double> accel(scene, ref);
      fn(accel);
      return;
    }
    case IntersectorKind::ReferenceFloat: {
      const ReferenceAccel<float> accel(scene, ref);
      fn(accel);
      return;
    }
  }
}

}  // namespace lumina
