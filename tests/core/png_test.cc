#include "core/png.h"

#include <gtest/gtest.h>

#include "tests/support/test_support.h"

namespace gtrs::core {
namespace {

Image Gradient(int w, int h) {
  Image im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = im.pixel(x, y);
      p[0] = static_cast<uint8_t>(x * 7), p[1] = static_cast<uint8_t>(y * 13),
      p[2] = static_cast<uint8_t>(x ^ y);
    }
  return im;
}

TEST(Png, ImagesAndLabelRastersRoundTripExactly) {
  const Image im = Gradient(37, 11);
  const std::vector<uint8_t> bytes = EncodePng(im);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes[1], 'P');
  EXPECT_EQ(DecodePng(bytes, "x"), im);
  EXPECT_EQ(EncodePng(im), bytes);  // deterministic
  LabelImage labels;
  labels.width = 5;
  labels.height = 3;
  labels.labels = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 255};
  const LabelImage back = DecodeLabelPng(EncodePng(labels), 0.25, "bev");
  EXPECT_EQ(back.labels, labels.labels);
  EXPECT_EQ(back.width, 5);
  EXPECT_EQ(back.resolution_m, 0.25);
}

TEST(Png, BadBytesAreRefusedNamingWhere) {
  testing::ExpectInputError(
      [] {
        DecodePng({1, 2, 3}, "frame 7: front");
      },
      "frame 7: front", {"not a readable PNG"});
  testing::ExpectInputError([] { DecodePng({}, "frame 7: back"); }, "frame 7: back",
                            {"not a readable PNG"});
  // A colour picture is not a label raster.
  testing::ExpectInputError([] { DecodeLabelPng(EncodePng(Gradient(4, 4)), 0.0, "bev"); }, "bev",
                            {"8-bit label"});
  // A truncated file is refused, not half-read.
  std::vector<uint8_t> cut = EncodePng(Gradient(64, 64));
  cut.resize(cut.size() / 2);
  EXPECT_THROW(DecodePng(cut, "cut"), InputError);
}

}  // namespace
}  // namespace gtrs::core
