#include "output/image_writer.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "check/image_compare.h"
#include "output/exr_file.h"
#include "util/error.h"

namespace lumina {
namespace {

namespace fs = std::filesystem;

class ImageWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("lumina-writer-" + std::to_string(::getpid()) + "-" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  static Film gradient(const AovSet& aovs) {
    Film f(4, 3, aovs);
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 4; ++x) {
        const size_t i = f.index(x, y);
        f.color[i] = Color(float(x) * 0.25f, float(y) * 0.5f, 4.f);  // HDR: over 1
        f.alpha[i] = x == 0 ? 0.f : 1.f;
        if (aovs.depth) f.depth[i] = 1000.f + float(i) + 0.125f;  // needs more than half precision
        if (aovs.normal) f.normal[i] = Vec3f(0, 0, 1);
        if (aovs.albedo) f.albedo[i] = Color(0.5f, 0.25f, 0.125f);
        if (aovs.object) f.objectId[i] = float(i + 3000);
      }
    return f;
  }

  std::vector<std::string> tempFiles() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().filename().string().find(".tmp") != std::string::npos) names.push_back(e.path().string());
    return names;
  }

  fs::path dir;
};

TEST_F(ImageWriterTest, ExrIsHalfRgbaByDefaultAndReadsBack) {
  const std::string path = (dir / "a.exr").string();
  writeImage(gradient({}), path);
  auto in = OIIO::ImageInput::open(path);
  ASSERT_TRUE(in);
  const OIIO::ImageSpec& spec = in->spec();
  EXPECT_EQ(spec.width, 4);
  EXPECT_EQ(spec.height, 3);
  ASSERT_EQ(spec.nchannels, 4);
  EXPECT_EQ(spec.channelnames, (std::vector<std::string>{"R", "G", "B", "A"}));
  EXPECT_EQ(spec.format, OIIO::TypeDesc::HALF);
  EXPECT_EQ(spec.alpha_channel, 3);
  std::vector<float> px(4 * 3 * 4);
  ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, px.data()));
  // Values are multiples of 1/4 and 4.0, exact in half; row 0 is the top.
  const size_t i = (2 * 4 + 3) * 4;  // pixel (3, 2)
  EXPECT_EQ(px[i + 0], 0.75f);
  EXPECT_EQ(px[i + 1], 1.0f);
  EXPECT_EQ(px[i + 2], 4.0f);
  EXPECT_EQ(px[i + 3], 1.0f);
  EXPECT_EQ(px[3], 0.0f);  // alpha of pixel (0, 0)
  EXPECT_TRUE(tempFiles().empty());
}

TEST_F(ImageWriterTest, FloatOptionWritesFullFloat) {
  const std::string path = (dir / "f.exr").string();
  WriteOptions o;
  o.fullFloat = true;
  writeImage(gradient({}), path, o);
  auto in = OIIO::ImageInput::open(path);
  ASSERT_TRUE(in);
  EXPECT_EQ(in->spec().format, OIIO::TypeDesc::FLOAT);
}

TEST_F(ImageWriterTest, AovChannelsHaveCompositingNames) {
  AovSet all;
  all.depth = all.normal = all.albedo = all.object = true;
  const std::string path = (dir / "aov.exr").string();
  writeImage(gradient(all), path);
  OIIO::ImageBuf buf(path);
  ASSERT_TRUE(buf.read(0, 0, true, OIIO::TypeDesc::FLOAT));
  const OIIO::ImageSpec& spec = buf.spec();
  std::vector<std::string> names = spec.channelnames;
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"A", "B", "G", "N.X", "N.Y", "N.Z", "R", "Z", "albedo.B", "albedo.G",
                                             "albedo.R", "object"}));
  const int z = spec.channelindex("Z"), obj = spec.channelindex("object"), nz = spec.channelindex("N.Z");
  ASSERT_GE(z, 0);
  EXPECT_EQ(spec.channelformat(z), OIIO::TypeDesc::FLOAT);
  EXPECT_EQ(spec.channelformat(obj), OIIO::TypeDesc::FLOAT);
  // Full float survives for depth and ids (1005.125 and 3005 are not representable in half).
  EXPECT_EQ(buf.getchannel(1, 1, 0, z), 1005.125f);
  EXPECT_EQ(buf.getchannel(1, 1, 0, obj), 3005.f);
  EXPECT_EQ(buf.getchannel(1, 1, 0, nz), 1.f);
  EXPECT_EQ(buf.getchannel(1, 1, 0, spec.channelindex("albedo.G")), 0.25f);
}

TEST_F(ImageWriterTest, PngIsSrgbEncoded8Bit) {
  const std::string path = (dir / "p.png").string();
  writeImage(gradient({}), path);
  OIIO::ImageBuf buf(path);
  ASSERT_TRUE(buf.read(0, 0, true, OIIO::TypeDesc::UINT8));
  EXPECT_EQ(buf.spec().nchannels, 3);
  EXPECT_EQ(buf.spec().format, OIIO::TypeDesc::UINT8);
  float v[3];
  buf.getpixel(2, 1, v);  // linear (0.5, 0.5, 4.0)
  // sRGB(0.5) = 1.055 * 0.5^(1/2.4) - 0.055 = 0.7354 -> 188/255; 4.0 clips to 255.
  EXPECT_EQ(std::lround(v[0] * 255.f), 188);
  EXPECT_EQ(std::lround(v[2] * 255.f), 255);
}

TEST(ToneMap, SrgbTransferFunction) {
  EXPECT_EQ(linearToSrgb(0.f), 0.f);
  EXPECT_EQ(linearToSrgb(1.f), 1.f);
  EXPECT_FLOAT_EQ(linearToSrgb(0.002f), 12.92f * 0.002f);  // the linear toe
  EXPECT_EQ(linearToSrgb(7.f), 1.f);
  EXPECT_EQ(linearToSrgb(-1.f), 0.f);
  EXPECT_EQ(linearToSrgb(NAN), 0.f);
}

TEST_F(ImageWriterTest, ReplacesAnExistingFileWholeAndLeavesNoTemporary) {
  const std::string path = (dir / "keep.exr").string();
  writeImage(gradient({}), path);
  AovSet depth;
  depth.depth = true;
  writeImage(gradient(depth), path);
  auto in = OIIO::ImageInput::open(path);
  ASSERT_TRUE(in);
  EXPECT_EQ(in->spec().nchannels, 5);
  EXPECT_TRUE(tempFiles().empty());
}

TEST_F(ImageWriterTest, FailedWriteThrowsOneLineAndLeavesNoTemporary) {
  try {
    writeImage(gradient({}), (dir / "no-such-dir" / "x.exr").string());
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("x.exr"), std::string::npos);
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
  EXPECT_TRUE(tempFiles().empty());
}

TEST_F(ImageWriterTest, WritableChecksHappenBeforeRendering) {
  EXPECT_THROW(checkWritable((dir / "x.tiff").string()), InputError);
  EXPECT_THROW(checkWritable(dir.string() + "/"), InputError);
  EXPECT_THROW(checkWritable((dir / "missing" / "x.exr").string()), InputError);
  fs::create_directories(dir / "folder.exr");
  EXPECT_THROW(checkWritable((dir / "folder.exr").string()), InputError);
  EXPECT_NO_THROW(checkWritable((dir / "ok.exr").string()));
}

float fromBits(uint32_t b) {
  float v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

// The table encoder must give exactly lround(255 * linearToSrgb(v)). A sweep alone would
// miss a threshold that is one ulp off, so at every step in the code the sweep meets,
// the exact float where the formula steps is found by bisection and both of its sides
// are checked.
TEST(ToneMap, TableEncoderIsExactlyTheFormulaAtEveryStep) {
  const Srgb8Encoder encode;
  const auto exact = [](float v) { return int(std::lround(255.f * linearToSrgb(v))); };
  uint32_t prev = 0;
  int steps = 0;
  for (uint32_t b = 0; b <= 0x3f800000u; b += 4093) {
    const float v = fromBits(b);
    ASSERT_EQ(int(encode(v)), exact(v)) << v;
    if (exact(v) != exact(fromBits(prev))) {
      uint32_t lo = prev, hi = b;
      while (hi - lo > 1) (exact(fromBits(lo + (hi - lo) / 2)) == exact(fromBits(lo)) ? lo : hi) = lo + (hi - lo) / 2;
      ASSERT_EQ(int(encode(fromBits(lo))), exact(fromBits(lo))) << fromBits(lo);
      ASSERT_EQ(int(encode(fromBits(hi))), exact(fromBits(hi))) << fromBits(hi);
      ++steps;
    }
    prev = b;
  }
  EXPECT_EQ(steps, 255);  // every code from 1 to 255 was reached at its own step
  for (float v : {1.f, 1.0000001f, 7.f, 1e30f, -0.f, -1.f, INFINITY, -INFINITY, NAN, 1e-45f})
    EXPECT_EQ(int(encode(v)), exact(v)) << v;
}

// Every compression OpenEXR offers is written as named, and the lossless ones give every
// value back bit for bit, read by OpenImageIO (a reader independent of the writer). The
// frame is a crop taller than one band of rows, so the band and window offsets are
// exercised: each value is distinct, so a row or column written in the wrong place shows.
TEST_F(ImageWriterTest, EveryCompressionIsWrittenAsNamedAndLosslessOnesAreExact) {
  AovSet aovs;
  aovs.depth = aovs.object = true;
  const PixelBounds window{5, 42, 30, 330};  // 37 x 300 of a 64 x 400 frame
  Film f(64, 400, window, aovs);
  for (int y = window.y0; y < window.y1; ++y)
    for (int x = window.x0; x < window.x1; ++x) {
      const size_t i = f.index(x, y);
      const float v = float((x + 37 * y) % 2048);  // integers up to 2048 are exact in half
      f.color[i] = Color(v, 2048.f - v, 0.5f * v);
      f.alpha[i] = float(y % 2);
      f.depth[i] = 1e4f + float(i) + 0.25f;  // needs float
      f.objectId[i] = float(i);
    }
  for (const std::string& name : compressionNames()) {
    const std::string path = (dir / (name + ".exr")).string();
    WriteOptions o;
    o.compression = parseCompression(name, "test");
    o.threads = 2;
    writeImage(f, path, o);
    OIIO::ImageBuf buf(path);
    ASSERT_TRUE(buf.read(0, 0, true, OIIO::TypeDesc::FLOAT)) << name;
    const OIIO::ImageSpec& spec = buf.spec();
    EXPECT_EQ(spec.get_string_attribute("compression"), name);
    EXPECT_EQ(spec.x, 5);
    EXPECT_EQ(spec.y, 30);
    EXPECT_EQ(spec.full_width, 64);
    EXPECT_EQ(spec.full_height, 400);
    const bool lossless = name == "none" || name == "rle" || name == "zips" || name == "zip" || name == "piz";
    if (!lossless) continue;
    const int z = spec.channelindex("Z"), obj = spec.channelindex("object"), g = spec.channelindex("G");
    long wrong = 0;
    for (int y = window.y0; y < window.y1; ++y)
      for (int x = window.x0; x < window.x1; ++x) {
        const size_t i = f.index(x, y);
        wrong += buf.getchannel(x, y, 0, 0) != f.color[i].x || buf.getchannel(x, y, 0, g) != f.color[i].y ||
                 buf.getchannel(x, y, 0, z) != f.depth[i] || buf.getchannel(x, y, 0, obj) != f.objectId[i];
      }
    EXPECT_EQ(wrong, 0) << name;
  }
  EXPECT_THROW(parseCompression("zip9", "--compression"), InputError);

  // The zip level trades time for size, and every level is lossless.
  std::vector<uintmax_t> sizes;
  for (int level : {1, 4, 9}) {
    const std::string path = (dir / ("zip" + std::to_string(level) + ".exr")).string();
    WriteOptions o;
    o.zipLevel = level;
    writeImage(f, path, o);
    sizes.push_back(fs::file_size(path));
    OIIO::ImageBuf buf(path);
    ASSERT_TRUE(buf.read(0, 0, true, OIIO::TypeDesc::FLOAT));
    EXPECT_EQ(buf.getchannel(17, 100, 0, buf.spec().channelindex("Z")), f.depth[f.index(17, 100)]);
  }
  EXPECT_GT(sizes[0], sizes[1]);
  EXPECT_GE(sizes[1], sizes[2]);
}

TEST_F(ImageWriterTest, OurExrReaderGivesBackWhatWasWritten) {
  AovSet aovs;
  aovs.depth = true;
  Film f = gradient(aovs);
  const std::string path = (dir / "r.exr").string();
  writeImage(f, path);
  const ExrPlanes p = readExrFile(path);
  EXPECT_EQ(p.names, (std::vector<std::string>{"A", "B", "G", "R", "Z"}));  // OpenEXR's sorted order
  EXPECT_EQ(p.types[size_t(p.channelIndex("R"))], ExrType::Half);
  EXPECT_EQ(p.types[size_t(p.channelIndex("Z"))], ExrType::Float);
  EXPECT_EQ(p.planes[size_t(p.channelIndex("Z"))][5], f.depth[5]);
  EXPECT_EQ(p.planes[size_t(p.channelIndex("B"))][5], 4.f);
  const Film back = readColorImage(path);
  EXPECT_EQ(back.color[7], f.color[7]);
  EXPECT_THROW(readExrFile((dir / "missing.exr").string()), InputError);
}

TEST_F(ImageWriterTest, PngReferenceImagesAreDecodedFromSrgb) {
  const std::string path = (dir / "ref.png").string();
  Film f = gradient({});
  writeImage(f, path);
  const Film back = readColorImage(path);
  // 0.5 was encoded as 188/255, which decodes to 0.5029 (the nearest code's value).
  const size_t i = f.index(2, 1);
  EXPECT_NEAR(back.color[i].x, srgbToLinear(188.f / 255.f), 1e-7);
  EXPECT_EQ(back.color[i].z, 1.f);  // 4.0 clipped to white
}

// The figures are exact here: two pixels, one differing by 0.5 in one channel, the
// other by a NaN, which is flagged and kept out of the RMSE as compare tools do.
TEST(ImageCompare, FiguresAreExact) {
  Film a(2, 1, {}), b(2, 1, {});
  a.color[0] = Color(0.f, 0.f, 0.f);
  b.color[0] = Color(0.5f, 0.f, 0.f);
  a.color[1] = Color(0.25f, 0.25f, 0.25f);
  b.color[1] = Color(0.25f, 0.25f, NAN);
  const ImageDifference d = compareFilms(a, b, 0.1);
  EXPECT_DOUBLE_EQ(d.rmse, std::sqrt(0.25 / 6));
  EXPECT_DOUBLE_EQ(d.psnr, 20 * std::log10(1 / std::sqrt(0.25 / 6)));
  EXPECT_EQ(d.maxAbs, 0.5);
  EXPECT_EQ(d.shareOver, 0.5);
  EXPECT_TRUE(d.nonFinite);
  EXPECT_EQ(compareFilms(a, a).rmse, 0.0);
  EXPECT_TRUE(std::isinf(compareFilms(a, a).psnr));
}

}  // namespace
}  // namespace lumina
