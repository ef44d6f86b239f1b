#include "output/image_writer.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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

}  // namespace
}  // namespace lumina
