// libFuzzer entry point for fuzz_mtl: fuzzMtl in fuzz_targets.h says what it runs and
// checks. Anything escaping it ends the process: a finding.
#include <tbb/global_control.h>

#include <cstddef>
#include <cstdint>

#include "fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // One worker: the loaders' and the renderer's TBB loops run inline, so a run is
  // reproducible and uses one core.
  static tbb::global_control oneThread(tbb::global_control::max_allowed_parallelism, 1);
  lumina::fuzz::fuzzMtl(data, size);
  return 0;
}
