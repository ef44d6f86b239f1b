#pragma once
// Large buffers faulted in at once. On the VMs Lumina is measured on, a first touch of a
// 4 KB page costs 10-20 us (the fault goes through the hypervisor), while asking the
// kernel to populate a whole range costs under 1 us a page: a 10M-triangle OBJ took
// 300,000 faults, seconds of its load. Buffers whose final size is known are reserved
// and populated before they are filled.
#include <cstddef>
#include <vector>

namespace lumina {

// Populates the whole pages inside [p, p + bytes) for writing (MADV_POPULATE_WRITE,
// Linux 5.14 and later); does nothing where the kernel cannot, or for small ranges.
void populateForWrite(void* p, size_t bytes);

// v.reserve(n), with the new storage populated; v's contents are unchanged.
template <class T>
void reservePopulated(std::vector<T>& v, size_t n) {
  if (n <= v.capacity()) return;
  v.reserve(n);
  populateForWrite(v.data() + v.size(), (v.capacity() - v.size()) * sizeof(T));
}

}  // namespace lumina
