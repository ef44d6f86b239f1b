#pragma once
// The common case of a decimal number in a text file ("-0.387792"), read without
// std::from_chars's general algorithm, to the same double.
#include <cstdint>
#include <cstring>

namespace lumina {

// 10^k, exact in double, for the decimal readers' one division.
inline constexpr double kDecimalPow10[15] = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6, 1e7,
                                             1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14};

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
  const double v = double(m) / kDecimalPow10[fraction];
  out = negative ? -v : v;
  return q;
}

// The run of ASCII digits starting at p, if it is under 8 long, and its value: from the
// 8 bytes at p in a few integer operations, instead of a loop whose exit mispredicts
// once a number (the OBJ parser's indices and coordinates). Returns the run's length,
// 0 to 7, or 8 where all 8 bytes are digits (the run may go on; `value` is not set).
// p[0..7] must be readable.
inline int digitRun8(const char* p, uint32_t& value) {
  uint64_t w;
  std::memcpy(&w, p, 8);
  if constexpr (__BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__) w = __builtin_bswap64(w);  // p[0] in the low byte
  // Each byte minus '0': a digit gives 0-9, with no borrow into the byte above; the first
  // byte that is not a digit gives 0x0a-0xcf (which + 0x76 sets bit 7) or wraps past 0xcf
  // (bit 7 set already). Bytes past it may be garbled by its borrow or carry, and are not read.
  const uint64_t x = w - 0x3030303030303030ull;
  const uint64_t other = (x | (x + 0x7676767676767676ull)) & 0x8080808080808080ull;
  if (other == 0) return 8;
  const int n = __builtin_ctzll(other) >> 3;
  if (n == 0) return 0;
  // The n digits in the top bytes, zeros (leading zeros) below them, then the 8-digit
  // value in three steps: pairs of digits, pairs of pairs, the two halves.
  uint64_t d = x << (8 * (8 - n));
  d = d * 10 + (d >> 8);
  d = (((d & 0x000000ff000000ffull) * (100 + (1000000ull << 32))) +
       (((d >> 16) & 0x000000ff000000ffull) * (1 + (10000ull << 32)))) >>
      32;
  value = uint32_t(d);
  return n;
}

// simpleDecimalPrefix for text padded as the OBJ parser pads its chunks: 8 bytes are
// readable from any position up to `end`, and the byte at `end` is not a digit. The
// integer and the fraction are read as digit runs (digitRun8) where each is under 8
// digits long, and their integer m = integer 10^f + fraction is the one the digit loop
// makes, so the same division gives the same double; longer runs take the loop.
inline const char* paddedDecimalPrefix(const char* p, const char* end, double& out) {
  static constexpr uint64_t kTen[8] = {1, 10, 100, 1000, 10000, 100000, 1000000, 10000000};
  const char* q = p;
  const bool negative = q < end && *q == '-';
  if (negative) ++q;
  if (q >= end) return nullptr;
  uint32_t whole = 0, part = 0;
  const int nw = digitRun8(q, whole);
  if (nw == 0) return nullptr;  // no integer digit
  if (nw == 8) return simpleDecimalPrefix(p, end, out);
  q += nw;
  int nf = 0;
  if (q < end && *q == '.') {
    nf = digitRun8(q + 1, part);
    if (nf == 0) return nullptr;  // "5."
    if (nf == 8) return simpleDecimalPrefix(p, end, out);
    q += 1 + nf;
  }
  // At most 7 + 7 digits: under simpleDecimalPrefix's 15.
  const double v = double(uint64_t(whole) * kTen[nf] + part) / kDecimalPow10[nf];
  out = negative ? -v : v;
  return q;
}

}  // namespace lumina
