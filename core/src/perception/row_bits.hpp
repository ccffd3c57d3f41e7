#pragma once
// A byte mask row as bits (bit i = byte i is non-zero), and the next / previous
// set or clear bit: the run filters and the flood fill find run ends a word at
// a time instead of a byte at a time (internal to the perception module).
#include <algorithm>
#include <bit>
#include <cstdint>
#include <vector>

#include <opencv2/core/hal/intrin.hpp>

namespace sightline::detail {

inline int bitWords(int n) { return (n + 63) / 64; }

// bits[0 .. bitWords(n)) = the non-zero bytes of p[0 .. n); bits past n are 0.
inline void nonzeroBits(const uchar* p, int n, std::uint64_t* bits) {
  int i = 0;
#if CV_SIMD128
  const cv::v_uint8x16 zero = cv::v_setzero_u8();
  const auto zeros16 = [&](int at) { return static_cast<std::uint64_t>(cv::v_signmask(cv::v_load(p + at) == zero)); };
  for (; i + 64 <= n; i += 64)  // a word from four 16-byte compares
    bits[i >> 6] = ~(zeros16(i) | zeros16(i + 16) << 16 | zeros16(i + 32) << 32 | zeros16(i + 48) << 48);
  if (i + 16 <= n) {  // the last, partial word: its whole 16-byte groups, then the bytes left
    std::uint64_t word = 0;
    int k = i;
    for (; k + 16 <= n; k += 16) word |= (~zeros16(k) & 0xFFFFu) << (k - i);
    for (; k < n; ++k) word |= static_cast<std::uint64_t>(p[k] != 0) << (k - i);
    bits[i >> 6] = word;
    i += 64;
  }
#endif
  for (; i < n; i += 64) {  // the last, partial word (every word without SIMD)
    std::uint64_t word = 0;
    for (int k = i; k < std::min(n, i + 64); ++k) word |= static_cast<std::uint64_t>(p[k] != 0) << (k - i);
    bits[i >> 6] = word;
  }
}

// Word w of the bits, or of their complement.
inline std::uint64_t bitWord(const std::uint64_t* bits, int w, bool set) { return set ? bits[w] : ~bits[w]; }

// The first index >= from whose bit is `set`, or n when there is none below n.
inline int nextBit(const std::uint64_t* bits, int n, int from, bool set) {
  if (from >= n) return n;
  int w = from >> 6;
  const int words = bitWords(n);
  std::uint64_t x = bitWord(bits, w, set) & (~std::uint64_t{0} << (from & 63));
  while (x == 0) {
    if (++w >= words) return n;
    x = bitWord(bits, w, set);
  }
  return std::min(n, w * 64 + std::countr_zero(x));
}

// The last index <= from whose bit is `set`, or -1.
inline int prevBit(const std::uint64_t* bits, int from, bool set) {
  if (from < 0) return -1;
  int w = from >> 6;
  std::uint64_t x = bitWord(bits, w, set) & (~std::uint64_t{0} >> (63 - (from & 63)));
  while (x == 0) {
    if (--w < 0) return -1;
    x = bitWord(bits, w, set);
  }
  return w * 64 + 63 - std::countl_zero(x);
}

// The bits of word w that lie in a .. b (inclusive; the range meets the word).
inline std::uint64_t wordRange(int w, int a, int b) {
  const int lo = std::max(a, w * 64) - w * 64, hi = std::min(b, w * 64 + 63) - w * 64;
  return (~std::uint64_t{0} >> (63 - hi)) & (~std::uint64_t{0} << lo);
}

// Sets / clears bits a .. b (inclusive).
inline void setBits(std::uint64_t* bits, int a, int b) {
  for (int w = a >> 6; w <= b >> 6; ++w) bits[w] |= wordRange(w, a, b);
}
inline void clearBits(std::uint64_t* bits, int a, int b) {
  for (int w = a >> 6; w <= b >> 6; ++w) bits[w] &= ~wordRange(w, a, b);
}

}  // namespace sightline::detail
