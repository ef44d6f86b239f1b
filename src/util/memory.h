#pragma once
// Large buffers faulted in at once. On the VMs Lumina is measured on, a first touch of a
// 4 KB page costs 10-20 us (the fault goes through the hypervisor), while asking the
// kernel to populate a whole range costs under 1 us a page: a 10M-triangle OBJ took
// 300,000 faults, seconds of its load. Buffers whose final size is known are reserved
// and populated before they are filled, in transparent huge pages where the kernel
// has them: populated in 4 KB pages, the hypervisor still faulted each one in on its
// first write (a 1024x768 film with four AOVs took 60 ms to fill, 10 ms in 2 MB pages).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace lumina {

// Populates the whole pages inside [p, p + bytes) for writing (MADV_POPULATE_WRITE,
// Linux 5.14 and later), as transparent huge pages where it may (MADV_HUGEPAGE); does
// nothing where the kernel cannot, or for small ranges.
void populateForWrite(void* p, size_t bytes);

// v.reserve(n), with the new storage populated; v's contents are unchanged.
template <class T>
void reservePopulated(std::vector<T>& v, size_t n) {
  if (n <= v.capacity()) return;
  v.reserve(n);
  populateForWrite(v.data() + v.size(), (v.capacity() - v.size()) * sizeof(T));
}

// For a vector that grows into storage reserved ahead of time (an upper bound, mostly
// never touched): whenever its end comes within kEarly of what is populated, populates
// on to the first 2 MB boundary at least a window further, so that it faults in a window
// at a time instead of a page at a time, and never more than two windows past what it
// holds (tests/util/memory_test.cpp). The windows after the first are whole 2 MB pages,
// which populateForWrite takes as transparent huge pages: populated in 4 KB pages (1 MB
// windows), each page still cost the hypervisor a fault on its first write, and the
// 10M-triangle OBJ's parse spent a third of its time in the stores that took them.
class PopulateAhead {
 public:
  static constexpr size_t kWindow = size_t(2) << 20;
  static constexpr size_t kEarly = 4096;

  template <class T>
  void operator()(std::vector<T>& v) {
    const char* end = reinterpret_cast<const char*>(v.data() + v.size());
    const char* base = reinterpret_cast<const char*>(v.data());
    if (base != base_) {  // first call, or the vector moved: start over at its end
      base_ = base;
      populatedTo_ = size_t(end - base);
    }
    // A page early: a caller appends a few elements between calls, and a store into the
    // next window before it is populated would fault its first page in alone, which
    // keeps the kernel from making that window a huge page.
    if (size_t(end - base) + kEarly < populatedTo_) return;
    const size_t capacityBytes = v.capacity() * sizeof(T);
    const uintptr_t from = uintptr_t(base) + populatedTo_;
    const uintptr_t to = (from + 2 * kWindow - 1) & ~uintptr_t(kWindow - 1);  // a 2 MB boundary, >= a window on
    const size_t bytes = std::min(size_t(to - from), capacityBytes - populatedTo_);
    populateForWrite(const_cast<char*>(base) + populatedTo_, bytes);
    populatedTo_ += std::max<size_t>(bytes, 1);
  }

 private:
  const char* base_ = nullptr;
  size_t populatedTo_ = 0;
};

}  // namespace lumina
