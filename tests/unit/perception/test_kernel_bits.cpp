// The mask kernels of the run filters and the fusion hold to their plain
// definitions, written out here: nonzeroBits (row_bits.hpp) bit by bit, for
// every length and alignment its 64- and 16-byte loops and tail meet.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "../../../core/src/perception/row_bits.hpp"

using namespace sightline;

TEST(KernelBits, nonzeroBits_equalsItsByteDefinition_forEveryLengthAndOffset) {
  cv::RNG rng(21);
  std::vector<uchar> bytes(300);
  for (int n = 0; n <= 260; ++n)
    for (int offset = 0; offset < 3; ++offset) {
      for (uchar& b : bytes) b = rng.uniform(0, 4) == 0 ? static_cast<uchar>(rng.uniform(1, 256)) : 0;
      const uchar* p = bytes.data() + offset;
      std::vector<std::uint64_t> bits(static_cast<size_t>(detail::bitWords(n)) + 1, 0xA5A5A5A5A5A5A5A5ull);
      detail::nonzeroBits(p, n, bits.data());
      for (int k = 0; k < detail::bitWords(n) * 64; ++k) {
        const bool want = k < n && p[k] != 0;
        const bool got = (bits[static_cast<size_t>(k >> 6)] >> (k & 63)) & 1;
        ASSERT_EQ(want, got) << "n " << n << ", offset " << offset << ", bit " << k;
      }
      // Only its own words are written.
      ASSERT_EQ(bits.back(), 0xA5A5A5A5A5A5A5A5ull) << "n " << n;
    }
}
