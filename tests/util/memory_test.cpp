#include "util/memory.h"

#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <vector>

namespace lumina {
namespace {

// Whether madvise(MADV_POPULATE_WRITE) works here (Linux 5.14 and later), asked of a
// mapping of our own.
bool kernelPopulates() {
#ifdef MADV_POPULATE_WRITE
  const size_t bytes = size_t(1) << 20;
  void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) return false;
  const bool ok = madvise(p, bytes, MADV_POPULATE_WRITE) == 0;
  munmap(p, bytes);
  return ok;
#else
  return false;
#endif
}

// The first page from the page-aligned `from` on that is not resident (mincore), looking
// at most `limit` bytes on; null if all of them are.
const char* firstAbsent(const char* from, size_t limit) {
  const size_t page = size_t(sysconf(_SC_PAGESIZE));
  std::vector<unsigned char> in((limit + page - 1) / page);
  if (mincore(const_cast<char*>(from), limit, in.data()) != 0) return from;
  for (size_t k = 0; k < in.size(); ++k)
    if (!(in[k] & 1)) return from + k * page;
  return nullptr;
}

// A vector grown into a large reservation with PopulateAhead after every append: at any
// moment the pages past its end are populated ahead of the stores (the next page is
// resident before anything is written to it), on to a 2 MB boundary (whole huge pages),
// and never more than two windows past its end.
TEST(PopulateAhead, PopulatesAheadOfTheStoresToA2MBBoundaryAndNoFurtherThanTwoWindows) {
  if (!kernelPopulates()) GTEST_SKIP() << "this kernel cannot populate ranges (MADV_POPULATE_WRITE)";
  constexpr size_t kReserve = size_t(64) << 20, kFill = size_t(20) << 20;  // bytes
  std::vector<uint32_t> v;
  v.reserve(kReserve / sizeof(uint32_t));
  PopulateAhead ahead;
  const uintptr_t page = uintptr_t(sysconf(_SC_PAGESIZE));
  int checks = 0;
  for (size_t i = 0; i < kFill / sizeof(uint32_t); ++i) {
    v.push_back(uint32_t(i));
    ahead(v);
    if (i % 997 != 0) continue;  // prime: the end comes up at every offset within a page
    const char* end = reinterpret_cast<const char*>(v.data() + v.size());
    // The page after the one the end is in: not written yet.
    const char* next = reinterpret_cast<const char*>((uintptr_t(end) + page - 1) & ~(page - 1));
    const char* absent = firstAbsent(next, 3 * PopulateAhead::kWindow);
    ASSERT_NE(absent, nullptr) << "more than two windows populated past the end";
    EXPECT_GT(absent, next) << "the next page was not populated ahead of the stores";
    EXPECT_EQ(uintptr_t(absent) % PopulateAhead::kWindow, 0u) << "the populated range ends off a 2 MB boundary";
    ++checks;
  }
  EXPECT_GT(checks, 5000);
}

}  // namespace
}  // namespace lumina
