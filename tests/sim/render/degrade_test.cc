#include "sim/render/degrade.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/image.h"
#include "tests/support/test_support.h"

namespace gtrs::render {
namespace {

constexpr const char* kWhere = "degrade spec";

// Gradients, a checkerboard, solid rectangles and thin lines: every op has
// structure to act on, and the result is the same on every run.
core::Image TestImage(int w = 256, int h = 64) {
  core::Image im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = im.pixel(x, y);
      p[0] = static_cast<uint8_t>(x * 255 / std::max(1, w - 1));
      p[1] = static_cast<uint8_t>(y * 255 / std::max(1, h - 1));
      p[2] = ((x * 16 / w + y * 4 / h) % 2) ? 200 : 40;
      if (x % 23 == 0 || y % 17 == 0) p[0] = p[1] = p[2] = 255;
    }
  const auto fill = [&](int x0, int y0, int x1, int y1, uint8_t r, uint8_t g, uint8_t b) {
    for (int y = y0 * h / 64; y < y1 * h / 64; ++y)
      for (int x = x0 * w / 256; x < x1 * w / 256; ++x) {
        uint8_t* p = im.pixel(x, y);
        p[0] = r, p[1] = g, p[2] = b;
      }
  };
  fill(20, 10, 60, 40, 230, 30, 30);
  fill(100, 30, 140, 60, 20, 20, 220);
  fill(180, 5, 240, 25, 10, 200, 60);
  return im;
}

core::Image Degraded(const std::string& spec, uint64_t stream = 1, core::Image im = TestImage()) {
  ApplyDegradations(im, ParseDegradeSpec(spec), stream);
  return im;
}

// Sum of absolute differences of horizontal (dx) or vertical neighbours.
double Variation(const core::Image& im, bool horizontal) {
  double sum = 0;
  for (int y = 0; y + !horizontal < im.height; ++y)
    for (int x = 0; x + horizontal < im.width; ++x)
      for (int c = 0; c < 3; ++c)
        sum += std::abs(im.pixel(x, y)[c] - im.pixel(x + horizontal, y + !horizontal)[c]);
  return sum;
}

double TotalVariation(const core::Image& im) { return Variation(im, true) + Variation(im, false); }

double MeanAbsDiff(const core::Image& a, const core::Image& b) {
  double sum = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) sum += std::abs(a.rgb[i] - b.rgb[i]);
  return sum / a.rgb.size();
}

double ChannelMean(const core::Image& im, int c) {
  double sum = 0;
  for (size_t i = c; i < im.rgb.size(); i += 3) sum += im.rgb[i];
  return sum / (im.rgb.size() / 3);
}

double ChangedFraction(const core::Image& a, const core::Image& b) {
  size_t changed = 0;
  for (size_t i = 0; i < a.rgb.size(); i += 3)
    changed += a.rgb[i] != b.rgb[i] || a.rgb[i + 1] != b.rgb[i + 1] || a.rgb[i + 2] != b.rgb[i + 2];
  return static_cast<double>(changed) / (a.rgb.size() / 3);
}

// ---- Parsing ----

TEST(DegradeSpecTest, FillsDefaults) {
  const DegradeSpec spec = ParseDegradeSpec("gauss, motion:length=3");
  ASSERT_EQ(spec.ops.size(), 2u);
  EXPECT_EQ(spec.ops[0], (DegradeOp{"gauss", {{"sigma", 1.0}}}));
  EXPECT_EQ(spec.ops[1], (DegradeOp{"motion", {{"angle", 0.0}, {"length", 3.0}}}));
  EXPECT_EQ(spec.seed, 0u);
}

TEST(DegradeSpecTest, ToStringIsCanonicalAndRoundTrips) {
  EXPECT_EQ(ParseDegradeSpec(" jpeg : quality = 50 , seed=3").ToString(), "jpeg:quality=50,seed=3");
  EXPECT_EQ(ParseDegradeSpec("color:r=2").ToString(),
            "color:b=1:brightness=0:contrast=1:g=1:jitter=0:r=2:saturation=1,seed=0");
  EXPECT_EQ(ParseDegradeSpec("").ToString(), "none,seed=0");
  const std::vector<std::string> texts = {
      "",
      "none,seed=9",
      "synthetic",
      "heavy,seed=18446744073709551615",
      "gauss:sigma=0.3333333333333333,motion:angle=-37.5:length=12.25,noise:sigma=1e-3:shot=0.07,"
      "jpeg:quality=1,color:brightness=-0.1:contrast=1.2:saturation=0.8:r=1.1:g=0.9:b=1.05:jitter="
      "0.01,"
      "warp:amp=0.1:cell=4,smear:count=100:size=1:length=0:stretch=10,floaters:count=0:radius=0.5:"
      "opacity=1,"
      "gauss,seed=12345",
  };
  for (const std::string& text : texts) {
    const DegradeSpec spec = ParseDegradeSpec(text);
    const DegradeSpec back = ParseDegradeSpec(spec.ToString());
    EXPECT_EQ(back, spec) << text << " -> " << spec.ToString();
    EXPECT_EQ(back.ToString(), spec.ToString());
  }
}

TEST(DegradeSpecTest, PresetsExpand) {
  const auto names = [](const DegradeSpec& s) {
    std::vector<std::string> out;
    for (const DegradeOp& op : s.ops) out.push_back(op.name);
    return out;
  };
  const DegradeSpec synthetic = ParseDegradeSpec("synthetic,seed=7");
  EXPECT_EQ(names(synthetic),
            (std::vector<std::string>{"warp", "smear", "floaters", "gauss", "jpeg"}));
  EXPECT_EQ(synthetic.seed, 7u);
  EXPECT_EQ(synthetic.ops[4].params.at("quality"), 70);
  EXPECT_EQ(synthetic.ops[1].params.at("count"), 2);

  const DegradeSpec heavy = ParseDegradeSpec("heavy");
  EXPECT_EQ(names(heavy),
            (std::vector<std::string>{"warp", "smear", "floaters", "gauss", "noise", "jpeg"}));
  EXPECT_GT(heavy.ops[0].params.at("amp"), synthetic.ops[0].params.at("amp"));
  EXPECT_GT(heavy.ops[1].params.at("count"), synthetic.ops[1].params.at("count"));
  EXPECT_GT(heavy.ops[3].params.at("sigma"), synthetic.ops[3].params.at("sigma"));
  EXPECT_LT(heavy.ops[5].params.at("quality"), synthetic.ops[4].params.at("quality"));

  // A preset composes with further ops, and its canonical form is its ops.
  const DegradeSpec more = ParseDegradeSpec("synthetic,noise");
  EXPECT_EQ(more.ops.size(), 6u);
  EXPECT_EQ(ParseDegradeSpec(synthetic.ToString()), synthetic);
}

TEST(DegradeSpecTest, NoneAndEmptyHaveNoOps) {
  for (const std::string text : {"", "none", "  none  ", " "}) {
    EXPECT_TRUE(ParseDegradeSpec(text).empty()) << "'" << text << "'";
  }
  const DegradeSpec seeded = ParseDegradeSpec("none,seed=4");
  EXPECT_TRUE(seeded.empty());
  EXPECT_EQ(seeded.seed, 4u);
  EXPECT_EQ(DegradeOpNames(),
            (std::vector<std::string>{"gauss", "motion", "noise", "jpeg", "color", "warp", "smear",
                                      "floaters", "fog", "dirt"}));
}

TEST(DegradeSpecTest, ErrorsNameTheProblem) {
  using gtrs::testing::ExpectInputError;
  const auto parse = [](const std::string& text) { return [text] { ParseDegradeSpec(text); }; };
  ExpectInputError(parse("gaus"), kWhere, {"'gaus'", "gauss", "floaters", "synthetic"});
  ExpectInputError(parse("gauss:sigm=1"), kWhere, {"gauss", "'sigm'", "sigma"});
  ExpectInputError(parse("smear:radius=3"), kWhere,
                   {"smear", "'radius'", "count", "length", "size", "stretch"});
  ExpectInputError(parse("gauss:sigma=abc"), kWhere, {"gauss:sigma", "'abc'", "not a number"});
  ExpectInputError(parse("gauss:sigma=nan"), kWhere, {"gauss:sigma", "'nan'"});
  ExpectInputError(parse("gauss:sigma=1x"), kWhere, {"gauss:sigma", "'1x'"});
  ExpectInputError(parse("gauss:sigma="), kWhere, {"gauss:sigma", "not a number"});
  ExpectInputError(parse("gauss:sigma=-1"), kWhere, {"gauss:sigma", "-1", "[0, 50]"});
  ExpectInputError(parse("jpeg:quality=0"), kWhere, {"jpeg:quality", "[1, 100]"});
  ExpectInputError(parse("jpeg:quality=101"), kWhere, {"jpeg:quality", "101", "[1, 100]"});
  ExpectInputError(parse("jpeg:quality=70.5"), kWhere, {"jpeg:quality", "integer"});
  ExpectInputError(parse("smear:count=2.5"), kWhere, {"smear:count", "integer"});
  ExpectInputError(parse("noise:sigma=2"), kWhere, {"noise:sigma", "[0, 1]"});
  ExpectInputError(parse("warp:cell=1"), kWhere, {"warp:cell", "[4, 4096]"});
  ExpectInputError(parse("gauss:sigma=1:sigma=2"), kWhere, {"gauss", "'sigma'", "twice"});
  ExpectInputError(parse("gauss:sigma"), kWhere, {"gauss", "'sigma'", "key=value"});
  ExpectInputError(parse("gauss,,jpeg"), kWhere, {"empty item 2"});
  ExpectInputError(parse("gauss,"), kWhere, {"empty item 2"});
  ExpectInputError(parse("seed=abc"), kWhere, {"seed", "'abc'"});
  ExpectInputError(parse("seed=-1"), kWhere, {"seed", "'-1'"});
  ExpectInputError(parse("seed=1,gauss,seed=2"), kWhere, {"seed given twice"});
  ExpectInputError(parse("synthetic:amp=1"), kWhere, {"preset 'synthetic'", "no keys"});
}

TEST(DegradeSpecTest, ApplyValidatesHandBuiltSpecs) {
  using gtrs::testing::ExpectInputError;
  core::Image im = TestImage();
  ExpectInputError(
      [&] {
        ApplyDegradations(im, DegradeSpec{{DegradeOp{"blur", {}}}, 0}, 0);
      },
      kWhere, {"'blur'", "gauss"});
  ExpectInputError(
      [&] {
        ApplyDegradations(im, DegradeSpec{{DegradeOp{"gauss", {{"sigma", -1}}}}, 0}, 0);
      },
      kWhere, {"gauss:sigma", "[0, 50]"});
  ExpectInputError(
      [&] {
        ApplyDegradations(im, DegradeSpec{{DegradeOp{"jpeg", {{"q", 5}}}}, 0}, 0);
      },
      kWhere, {"jpeg", "'q'", "quality"});
  EXPECT_EQ(im, TestImage());  // nothing applied before the error

  // Missing keys take defaults, as in parsing.
  core::Image a = TestImage(), b = TestImage();
  ApplyDegradations(a, DegradeSpec{{DegradeOp{"gauss", {}}}, 0}, 0);
  ApplyDegradations(b, ParseDegradeSpec("gauss"), 0);
  EXPECT_EQ(a, b);

  core::Image broken(4, 4);
  broken.rgb.resize(10);
  ExpectInputError([&] { ApplyDegradations(broken, ParseDegradeSpec("gauss"), 0); },
                   "degrade image", {"10 bytes", "4x4"});
}

// ---- Applying ----

// Each op with parameters that are not the identity.
std::string ActiveSpec(const std::string& op) {
  return op == "color" ? "color:brightness=0.1" : op;
}

TEST(DegradeApplyTest, EachOpKeepsSizeAndChangesTheImage) {
  const core::Image original = TestImage();
  for (const std::string& name : DegradeOpNames()) {
    const core::Image out = Degraded(ActiveSpec(name));
    EXPECT_EQ(out.width, original.width) << name;
    EXPECT_EQ(out.height, original.height) << name;
    EXPECT_EQ(out.rgb.size(), original.rgb.size()) << name;
    EXPECT_NE(out, original) << name;
  }
  for (const std::string preset : {"synthetic", "heavy"})
    EXPECT_NE(Degraded(preset), original) << preset;
}

TEST(DegradeApplyTest, NoneAndIdentityParamsLeaveTheImageUntouched) {
  const core::Image original = TestImage();
  EXPECT_EQ(Degraded("none"), original);
  EXPECT_EQ(Degraded(""), original);
  EXPECT_EQ(Degraded("gauss:sigma=0,motion:length=0,noise:sigma=0,color,warp:amp=0,"
                     "smear:count=0,floaters:count=0,floaters:opacity=0,fog:density=0,"
                     "dirt:count=0,dirt:opacity=0"),
            original);
}

TEST(DegradeApplyTest, SameSeedAndStreamGiveIdenticalBytes) {
  for (const std::string spec :
       {"heavy,seed=5", "synthetic", "noise:shot=0.1", "color:jitter=0.3"}) {
    EXPECT_EQ(Degraded(spec, 77), Degraded(spec, 77)) << spec;
  }
}

TEST(DegradeApplyTest, SeedAndStreamChangeRandomOps) {
  for (const std::string op :
       {"noise", "warp", "smear", "floaters", "fog", "dirt", "color:jitter=0.2", "synthetic"}) {
    EXPECT_NE(Degraded(op + ",seed=1", 3), Degraded(op + ",seed=2", 3)) << op;
    EXPECT_NE(Degraded(op + ",seed=1", 3), Degraded(op + ",seed=1", 4)) << op;
  }
  // Two copies of one op in a spec draw differently (the op index is mixed in).
  const DegradeOp noise = ParseDegradeSpec("noise").ops[0];
  core::Image repeated = TestImage();
  ApplyDegradations(repeated, DegradeSpec{{noise}, 1}, 0);
  ApplyDegradations(repeated, DegradeSpec{{noise}, 1}, 0);
  core::Image pair = TestImage();
  ApplyDegradations(pair, DegradeSpec{{noise, noise}, 1}, 0);
  EXPECT_NE(pair, repeated);  // equal if both copies reused op 0's draw
}

TEST(DegradeApplyTest, DeterministicOpsIgnoreTheSeed) {
  for (const std::string op : {"gauss", "motion", "jpeg", "color:brightness=0.1:saturation=0.5"}) {
    EXPECT_EQ(Degraded(op + ",seed=1", 3), Degraded(op + ",seed=2", 9)) << op;
  }
}

TEST(DegradeApplyTest, ThreadCountDoesNotChangeTheResult) {
  const int threads = cv::getNumThreads();
  const core::Image big = TestImage(1024, 256);
  // Parallel first: some OpenCV backends cannot raise the count again once
  // it has been set to 1.
  cv::setNumThreads(std::max(2, threads));
  const core::Image parallel = Degraded("heavy,motion:length=30:angle=20,seed=11", 5, big);
  cv::setNumThreads(1);
  const core::Image serial = Degraded("heavy,motion:length=30:angle=20,seed=11", 5, big);
  cv::setNumThreads(threads);
  EXPECT_EQ(serial, parallel);
}

TEST(DegradeApplyTest, TinyAndEmptyImagesAreHandled) {
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {3, 2}, {7, 300}, {300, 7}}) {
    const core::Image out = Degraded("heavy,motion,color:jitter=0.5", 1, TestImage(w, h));
    EXPECT_EQ(out.width, w);
    EXPECT_EQ(out.height, h);
    EXPECT_EQ(out.rgb.size(), static_cast<size_t>(w) * h * 3);
  }
  core::Image empty;
  ApplyDegradations(empty, ParseDegradeSpec("heavy"), 0);
  EXPECT_TRUE(empty.empty());
}

TEST(DegradeApplyTest, GaussReducesHighFrequencyEnergy) {
  const double before = TotalVariation(TestImage());
  const double mild = TotalVariation(Degraded("gauss:sigma=1"));
  const double strong = TotalVariation(Degraded("gauss:sigma=4"));
  EXPECT_LT(mild, 0.9 * before);
  EXPECT_LT(strong, mild);
}

TEST(DegradeApplyTest, MotionBlursAlongItsAngle) {
  // Vertical stripes only vary along x: a horizontal streak smooths them, a
  // vertical one leaves them.
  core::Image stripes(256, 64);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 256; ++x)
      for (int c = 0; c < 3; ++c) stripes.pixel(x, y)[c] = (x / 3) % 2 ? 220 : 30;
  const double before = Variation(stripes, true);
  const double across = Variation(Degraded("motion:length=12:angle=0", 1, stripes), true);
  const double along = Variation(Degraded("motion:length=12:angle=90", 1, stripes), true);
  EXPECT_LT(across, 0.5 * before);
  EXPECT_NEAR(along, before, 0.02 * before);
}

TEST(DegradeApplyTest, JpegLossGrowsAsQualityDrops) {
  const core::Image original = TestImage();
  const double q100 = MeanAbsDiff(Degraded("jpeg:quality=100"), original);
  const double q70 = MeanAbsDiff(Degraded("jpeg:quality=70"), original);
  const double q5 = MeanAbsDiff(Degraded("jpeg:quality=5"), original);
  EXPECT_LT(q100, q70);
  EXPECT_GT(q5, 2 * q70);

  // libjpeg's 4:2:0 chroma subsampling costs even quality 100 a few levels
  // at the test image's sharp colour edges; on smooth content it is close.
  core::Image smooth(256, 64);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 256; ++x) {
      uint8_t* p = smooth.pixel(x, y);
      p[0] = static_cast<uint8_t>(x), p[1] = static_cast<uint8_t>(y * 4), p[2] = 128;
    }
  EXPECT_LT(MeanAbsDiff(Degraded("jpeg:quality=100", 1, smooth), smooth), 1.0);
  EXPECT_GT(MeanAbsDiff(Degraded("jpeg:quality=5", 1, smooth), smooth), 5.0);
}

TEST(DegradeApplyTest, ColorShiftsMoveChannelMeans) {
  const core::Image original = TestImage();
  const core::Image brighter = Degraded("color:brightness=0.1");
  const core::Image darker = Degraded("color:brightness=-0.1");
  for (int c = 0; c < 3; ++c) {
    EXPECT_GT(ChannelMean(brighter, c), ChannelMean(original, c) + 15) << c;
    EXPECT_LT(ChannelMean(darker, c), ChannelMean(original, c) - 15) << c;
  }
  const core::Image red_half = Degraded("color:r=0.5");
  EXPECT_NEAR(ChannelMean(red_half, 0), ChannelMean(original, 0) / 2, 1.0);
  EXPECT_EQ(ChannelMean(red_half, 1), ChannelMean(original, 1));

  const core::Image grey = Degraded("color:saturation=0");
  for (size_t i = 0; i < grey.rgb.size(); i += 3) {
    ASSERT_EQ(grey.rgb[i], grey.rgb[i + 1]);
    ASSERT_EQ(grey.rgb[i], grey.rgb[i + 2]);
  }
}

TEST(DegradeApplyTest, NoiseHasTheRequestedSpread) {
  core::Image flat(256, 64);
  std::fill(flat.rgb.begin(), flat.rgb.end(), 128);
  const core::Image noisy = Degraded("noise:sigma=0.05", 1, flat);
  double sum = 0, sq = 0;
  for (uint8_t v : noisy.rgb) sum += v, sq += static_cast<double>(v) * v;
  const double n = noisy.rgb.size(), mean = sum / n;
  EXPECT_NEAR(mean, 128, 0.5);
  EXPECT_NEAR(std::sqrt(sq / n - mean * mean), 0.05 * 255, 0.05 * 255 * 0.05);
}

TEST(DegradeApplyTest, BlindViewsAreMidGreyEverywhere) {
  const core::Image blind = Degraded("blind");
  ASSERT_FALSE(blind.rgb.empty());
  for (uint8_t v : blind.rgb) ASSERT_EQ(v, 128);
  EXPECT_EQ(Degraded("blind", 1, TestImage(512, 128)).rgb,
            std::vector<uint8_t>(512 * 128 * 3, 128));
}

TEST(DegradeApplyTest, FogBlendsTowardsTheAirlightWithinItsDensity) {
  // A view already of the airlight's grey stays as it is, whatever the density.
  core::Image grey(256, 64);
  std::fill(grey.rgb.begin(), grey.rgb.end(), 204);  // 0.8 x 255
  EXPECT_EQ(Degraded("fog:density=1", 3, grey), grey);
  // On black every pixel is the airlight times the local t, and t lies in
  // density x [0.5, 1].
  core::Image black(256, 64);
  const double density = 0.6, shade = 0.8 * 255;
  const core::Image fogged = Degraded("fog:density=0.6", 3, black);
  int lo = 255, hi = 0;
  for (uint8_t v : fogged.rgb) lo = std::min<int>(lo, v), hi = std::max<int>(hi, v);
  EXPECT_GE(lo, std::floor(0.5 * density * shade));
  EXPECT_LE(hi, std::ceil(density * shade));
  EXPECT_GT(hi - lo, 10);  // the thickness varies across the view
  // Denser fog lowers the contrast of the test image monotonically.
  double previous = Variation(TestImage(), true);
  for (const std::string d : {"0.2", "0.5", "0.8"}) {
    const double v = Variation(Degraded("fog:density=" + d), true);
    EXPECT_LT(v, previous) << d;
    previous = v;
  }
}

TEST(DegradeApplyTest, DirtDarkensAndOccludes) {
  core::Image white(256, 64);
  std::fill(white.rgb.begin(), white.rgb.end(), 255);
  const core::Image dirty = Degraded("dirt:count=12:opacity=1", 5, white);
  // Opaque cores: some pixels are the dirt's own colour (at most 70 of 255
  // in red), none is brighter than before, and green never exceeds red.
  int dark = 0;
  for (size_t i = 0; i < dirty.rgb.size(); i += 3) {
    dark += dirty.rgb[i] <= 71;
    EXPECT_LE(dirty.rgb[i + 1], dirty.rgb[i]);
  }
  EXPECT_GT(dark, 50);
  // Half the opacity leaves the view half visible at a blob's core: red is
  // 255 + 0.5 x (c - 255) for the dirt's red c in [42, 70].
  const core::Image half = Degraded("dirt:count=1:opacity=0.5", 5, white);
  int min_red = 255;
  for (size_t i = 0; i < half.rgb.size(); i += 3) min_red = std::min<int>(min_red, half.rgb[i]);
  EXPECT_GE(min_red, 148);
  EXPECT_LE(min_red, 163);
}

TEST(DegradeApplyTest, PixelParamsScaleWithWidth) {
  // The same draws at twice the resolution cover the same share of the view.
  for (const std::string spec : {"floaters:count=8", "smear:count=3", "dirt:count=8"}) {
    const double small = ChangedFraction(Degraded(spec, 2, TestImage(256, 64)), TestImage(256, 64));
    const double large =
        ChangedFraction(Degraded(spec, 2, TestImage(512, 128)), TestImage(512, 128));
    EXPECT_GT(small, 0.01) << spec;
    EXPECT_NEAR(large / small, 1.0, 0.3) << spec << ": " << small << " vs " << large;
  }
}

}  // namespace
}  // namespace gtrs::render
