#include "util/decimal.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cstring>
#include <random>
#include <string>

namespace lumina {
namespace {

// What from_chars reads from s (which it must read whole).
double fromChars(const std::string& s) {
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  EXPECT_TRUE(r.ec == std::errc() && r.ptr == s.data() + s.size()) << s;
  return v;
}

// All of [p, end) read as simpleDecimalPrefix reads its start: true where the prefix is
// the whole text, `out` left alone otherwise (the form the first tests hold it to).
bool parseSimpleDecimal(const char* p, const char* end, double& out) {
  double v = 0;
  const char* q = simpleDecimalPrefix(p, end, v);
  if (!q || q != end) return false;
  out = v;
  return true;
}

bool sameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(SimpleDecimal, GivesFromCharsBitsOnRandomNumbersOfUpTo15Digits) {
  std::mt19937_64 rng(20261217);
  size_t read = 0;
  for (int i = 0; i < 400000; ++i) {
    const int digits = 1 + int(rng() % 15), point = int(rng() % uint64_t(digits));  // digits before the point
    std::string s = rng() % 2 ? "-" : "";
    for (int d = 0; d < digits; ++d) {
      if (d == point + 1) s += '.';
      s += char('0' + rng() % 10);
    }
    if (point + 1 == digits && rng() % 2) s += ".0";  // an integer, or one with a zero fraction
    double v = -1;
    const bool fast = parseSimpleDecimal(s.data(), s.data() + s.size(), v);
    if (!fast) {
      ASSERT_GT(std::count_if(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }), 15) << s;
      continue;
    }
    ++read;
    ASSERT_TRUE(sameBits(v, fromChars(s))) << s;
  }
  EXPECT_GT(read, 390000u);  // only "x.0" forms past 15 digits fall back
}

TEST(SimpleDecimal, ReadsTheEdgesExactlyAndLeavesTheRestToFromChars) {
  for (const char* s : {"0", "-0", "0.0", "-0.0", "123456789012345", "-12345678901234.5", "0.00000000000001", "0.1",
                        "0.3", "999999999999999", "9.99999999999999", "-0.387792"}) {
    double v = 7;
    ASSERT_TRUE(parseSimpleDecimal(s, s + std::strlen(s), v)) << s;
    EXPECT_TRUE(sameBits(v, fromChars(s))) << s;
  }
  for (const char* s : {"",
                        "-",
                        ".",
                        "5.",
                        ".5",
                        "-.5",
                        "+1",
                        "1e5",
                        "1E-3",
                        "1.5e0",
                        "1.2.3",
                        "1,5",
                        "inf",
                        "nan",
                        "-inf",
                        "0x10",
                        "1234567890123456",
                        "0.000000000000001",
                        "12 ",
                        " 12",
                        "--1"}) {
    double v = 7;
    EXPECT_FALSE(parseSimpleDecimal(s, s + std::strlen(s), v)) << s;
    EXPECT_EQ(v, 7) << s;  // left alone
  }
}

// The prefix form stops at the first character that cannot continue the number and says
// where; the caller (the OBJ parser) decides whether what follows ends the token.
TEST(SimpleDecimal, PrefixStopsAtTheNumbersEndAndRefusesWhatIsNotOne) {
  const struct {
    const char* text;
    size_t length;  // of the number at its start
  } stops[] = {
      {"-0.107847 0.091387", 9}, {"12\t3", 2}, {"1.5e3", 3}, {"1.2.3", 3}, {"7/8/9", 1}, {"0.3\r", 3}, {"42", 2},
      {"123456789012345 ", 15}};
  for (const auto& c : stops) {
    const char* end = c.text + std::strlen(c.text);
    double v = 7;
    const char* q = simpleDecimalPrefix(c.text, end, v);
    ASSERT_EQ(q, c.text + c.length) << c.text;
    EXPECT_TRUE(sameBits(v, fromChars(std::string(c.text, c.length)))) << c.text;
  }
  for (const char* s : {"", "-", " 1", ".5", "5. ", "+1", "x1", "1234567890123456 "}) {
    double v = 7;
    EXPECT_EQ(simpleDecimalPrefix(s, s + std::strlen(s), v), nullptr) << s;
    EXPECT_EQ(v, 7) << s;  // left alone
  }
}

// Every run length from 0 to 8, with every byte that is not a digit ending it (and
// digits past that byte, which must not count), against a loop over the digits.
TEST(DigitRun, GivesTheRunsLengthAndValueForEveryLengthAndTerminator) {
  std::mt19937_64 rng(20261223);
  for (int length = 0; length <= 8; ++length)
    for (int stop = 0; stop < 256; ++stop) {
      if (stop >= '0' && stop <= '9') continue;
      for (int trial = 0; trial < 20; ++trial) {
        char text[16];
        uint32_t expected = 0;
        for (int k = 0; k < length; ++k) {
          text[k] = char('0' + rng() % 10);
          expected = expected * 10u + uint32_t(text[k] - '0');
        }
        text[length] = char(stop);
        for (int k = length + 1; k < 16; ++k) text[k] = char('0' + rng() % 10);
        uint32_t value = 12345;
        const int run = digitRun8(text, value);
        if (length == 8) {
          ASSERT_EQ(run, 8);
          continue;
        }
        ASSERT_EQ(run, length) << "stop byte " << stop;
        if (length > 0) {
          ASSERT_EQ(value, expected) << std::string(text, size_t(length));
        }
      }
    }
}

// The padded form against the loop's on random numbers of up to 15 digits, each followed
// by a space and then digits (what the next coordinate of a line may hold).
TEST(SimpleDecimal, PaddedPrefixGivesTheLoopsEndAndBits) {
  std::mt19937_64 rng(20261224);
  for (int i = 0; i < 400000; ++i) {
    const int digits = 1 + int(rng() % 15), point = int(rng() % uint64_t(digits));
    std::string s = rng() % 2 ? "-" : "";
    for (int d = 0; d < digits; ++d) {
      if (d == point + 1) s += '.';
      s += char('0' + rng() % 10);
    }
    if (rng() % 8 == 0) s += '.';  // "5." and "1.2." forms
    const size_t length = s.size();
    s += rng() % 2 ? ' ' : '\n';
    for (int k = 0; k < 8; ++k) s += char('0' + rng() % 10);
    const char* end = s.data() + length;
    double loop = -1, padded = -2;
    const char* expected = simpleDecimalPrefix(s.data(), end, loop);
    const char* got = paddedDecimalPrefix(s.data(), end, padded);
    ASSERT_EQ(got, expected) << s;
    if (got) {
      ASSERT_TRUE(sameBits(padded, loop)) << s;
    }
  }
}

}  // namespace
}  // namespace lumina
