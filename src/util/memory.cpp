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
  if (end <= begin) return;
  // Transparent huge pages where the range holds whole ones: the hypervisor backs a
  // populated 4 KB page only on its first write, one fault each, and a 2 MB page at once.
  // The advice is withdrawn once the range is populated: the range can outlive the
  // buffer (as free heap), and khugepaged would fill such ranges back into 2 MB pages.
  // Where THP is off, or the kernel finds no 2 MB page (after compacting, which can stall
  // the call), the pages come in 4 KB pages as before.
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  const uintptr_t hugeBegin = (begin + kHuge - 1) & ~(kHuge - 1), hugeEnd = end & ~(kHuge - 1);
  const bool huge =
      hugeEnd > hugeBegin && madvise(reinterpret_cast<void*>(hugeBegin), hugeEnd - hugeBegin, MADV_HUGEPAGE) == 0;
  // A failure (an older kernel: EINVAL) only means the pages fault in on first touch.
  madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);
  if (huge) madvise(reinterpret_cast<void*>(hugeBegin), hugeEnd - hugeBegin, MADV_NOHUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

}  // namespace lumina
