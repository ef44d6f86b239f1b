#include "util/cpu.h"

#include <cpuid.h>

namespace lumina {

namespace {

// XCR0: which register states the OS saves on a context switch.
unsigned long long xcr0() {
  unsigned lo = 0, hi = 0;
  __asm__("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
  return (static_cast<unsigned long long>(hi) << 32) | lo;
}

// CPUID leaf 1 ECX: OSXSAVE (bit 27) and AVX (bit 28), both needed before XGETBV and VEX;
// then whether the OS saves every register state in `states` (XCR0 bits).
bool osSaves(unsigned ecx, unsigned long long states) {
  if (!(ecx & (1u << 27)) || !(ecx & (1u << 28))) return false;
  return (xcr0() & states) == states;
}

// Read from CPUID directly: clang 14's __builtin_cpu_supports does not know "f16c".
bool detectF16c() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d)) return false;
  return (c & (1u << 29)) && osSaves(c, 0x6u);  // XMM and YMM
}

bool detectAvx512f() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d)) return false;
  const unsigned leaf1 = c;
  if (!__get_cpuid_count(7, 0, &a, &b, &c, &d) || !(b & (1u << 16))) return false;  // AVX512F
  return osSaves(leaf1, 0xe6u);  // XMM, YMM, opmask, ZMM0-15 upper halves, ZMM16-31
}

bool detectAvx2() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d)) return false;
  const unsigned leaf1 = c;
  if (!__get_cpuid_count(7, 0, &a, &b, &c, &d) || !(b & (1u << 5))) return false;  // AVX2
  return osSaves(leaf1, 0x6u);                                                     // XMM and YMM
}

}  // namespace

bool cpuHasAvx2() {
  static const bool yes = detectAvx2();
  return yes;
}

bool cpuHasF16c() {
  static const bool yes = detectF16c();
  return yes;
}

bool cpuHasAvx512f() {
  static const bool yes = detectAvx512f();
  return yes;
}

}  // namespace lumina
