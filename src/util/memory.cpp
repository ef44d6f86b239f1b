#include "util/memory.h"

#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>

namespace lumina {

void populateForWrite(void* p, size_t bytes) {
#ifdef MADV_POPULATE_WRITE
  constexpr size_t kMinBytes = 256 * 1024;  // below this, faulting on demand costs little
  if (bytes < kMinBytes) return;
  const uintptr_t page = uintptr_t(sysconf(_SC_PAGESIZE));
  const uintptr_t begin = (uintptr_t(p) + page - 1) & ~(page - 1);
  const uintptr_t end = (uintptr_t(p) + bytes) & ~(page - 1);
  // A failure (an older kernel: EINVAL) only means the pages fault in on first touch.
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);
#else
  (void)p;
  (void)bytes;
#endif
}

}  // namespace lumina
