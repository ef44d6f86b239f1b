#pragma once
// The common case of a decimal number in a text file ("-0.387792"), read without
// std::from_chars's general algorithm, to the same double.
#include <cstdint>

namespace lumina {

// Reads the number at the start of [p, end), [-]digits.digits with 1 to 15 digits in all
// (at least one each side of the point, the point optional), into `out`, and returns
// where it ends; returns nullptr, leaving `out` alone, where the start is not of that
// form (no digit, "5.", more digits). What follows is the caller's to check: an OBJ
// parser reads a coordinate up to its line's end and takes it where a space follows, in
// one pass instead of a scan for the token's end and another over its digits.
// The result is from_chars's, bit for bit: the digits make an integer m below
// 10^15 < 2^53 and the point a power of ten 10^k with k <= 14, both exact in double, so
// m / 10^k is one correctly rounded division, and a correctly rounded result is the one
// from_chars gives.
inline const char* simpleDecimalPrefix(const char* p, const char* end, double& out) {
  static constexpr double kPow10[15] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14};
  const bool negative = p < end && *p == '-';
  if (negative) ++p;
  uint64_t m = 0;
  int digits = 0, fraction = 0;
  const char* q = p;
  for (; q < end && unsigned(*q - '0') < 10u; ++q, ++digits) m = m * 10u + uint64_t(*q - '0');
  if (q == p) return nullptr;  // no integer digit
  if (q < end && *q == '.') {
    const char* f = ++q;
    for (; q < end && unsigned(*q - '0') < 10u; ++q, ++digits) m = m * 10u + uint64_t(*q - '0');
    fraction = int(q - f);
    if (fraction == 0) return nullptr;  // "5."
  }
  if (digits > 15) return nullptr;
  const double v = double(m) / kPow10[fraction];
  out = negative ? -v : v;
  return q;
}

// Reads all of [p, end) as simpleDecimalPrefix reads its start, and returns true; returns
// false, leaving `out` alone, for anything else (exponents, more digits, a leading '+' or
// '.', inf, nan), which the caller reads with from_chars.
inline bool parseSimpleDecimal(const char* p, const char* end, double& out) {
  double v = 0;  // set wherever the prefix is all of it (GCC cannot see that)
  const char* q = simpleDecimalPrefix(p, end, v);
  if (!q || q != end) return false;
  out = v;
  return true;
}

}  // namespace lumina
