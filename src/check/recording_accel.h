#pragma once
// Forwards to an intersector and keeps a copy of every ray asked of it, per thread, with
// the shape of each call (one ray or a packet, closest hit or any hit), so that the same
// work can be replayed without shading (tools/bench) or compared (lumina check).
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <tuple>
#include <vector>

#include "accel/intersector.h"

namespace lumina {

struct RecordedCall {
  uint32_t first, count;
  bool occlusion, batch;
};

struct RecordedRays {
  std::vector<Ray> rays;
  std::vector<RecordedCall> calls;
};

template <class Inner>
class RecordingAccel {
 public:
  explicit RecordingAccel(const Inner& inner) : inner_(inner) {}
  bool intersect(const Ray& r, Hit& h) const {
    record(&r, 1, false, false);
    return inner_.intersect(r, h);
  }
  bool occluded(const Ray& r) const {
    record(&r, 1, true, false);
    return inner_.occluded(r);
  }
  void intersect(const Ray* rays, Hit* hits, size_t n) const {
    record(rays, n, false, true);
    inner_.intersect(rays, hits, n);
  }
  void occluded(const Ray* rays, bool* blocked, size_t n) const {
    record(rays, n, true, true);
    inner_.occluded(rays, blocked, n);
  }

  // Every thread's rays and calls, each thread's in its tracing order.
  std::vector<RecordedRays> takeCalls() const {
    std::vector<RecordedRays> all;
    for (auto& r : log_) all.push_back(r);
    return all;
  }

  // All rays; sorted: in a canonical order (for reports), else in tracing order.
  std::vector<Ray> takeRays(bool sorted = true) const {
    std::vector<Ray> all;
    for (auto& r : log_) all.insert(all.end(), r.rays.begin(), r.rays.end());
    if (!sorted) return all;
    // Thread interleaving differs run to run; a canonical order keeps reports stable.
    std::sort(all.begin(), all.end(), [](const Ray& a, const Ray& b) {
      return std::tie(a.kind, a.org.x, a.org.y, a.org.z, a.dir.x, a.dir.y, a.dir.z, a.tfar) <
             std::tie(b.kind, b.org.x, b.org.y, b.org.z, b.dir.x, b.dir.y, b.dir.z, b.tfar);
    });
    return all;
  }

 private:
  void record(const Ray* rays, size_t n, bool occlusion, bool batch) const {
    RecordedRays& r = log_.local();
    r.calls.push_back({uint32_t(r.rays.size()), uint32_t(n), occlusion, batch});
    r.rays.insert(r.rays.end(), rays, rays + n);
  }

  const Inner& inner_;
  mutable tbb::enumerable_thread_specific<RecordedRays> log_;
};

}  // namespace lumina
