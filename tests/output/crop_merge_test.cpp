// Farm splitting: crops keep their place in the frame and their pixels, and merge puts
// the parts back together exactly or refuses.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "support/exr_image.h"
#include "support/run_cli.h"
#include "support/temp_dir.h"

namespace lumina {
namespace {

namespace fs = std::filesystem;
using test::readExr;
using test::runLumina;

class CropMerge : public test::TempDirTest {
 protected:
  // An odd frame size, so crop fractions do not land on whole pixels.
  test::CliResult renderPart(const std::string& out, const std::string& window, const std::string& aovs = "all") {
    return runLumina("render scenes/showcase.json -q --width 101 --height 67 --spp 2 --tile-size 16 --aov " + aovs +
                     " " + window + " -o " + file(out));
  }
};

TEST_F(CropMerge, CropsAreBitIdenticalToTheSamePixelsOfAFullRender) {
  ASSERT_EQ(renderPart("full.exr", "").exitCode, 0);
  const test::ExrImage full = readExr(file("full.exr"));
  ASSERT_TRUE(full.ok);
  struct Case {
    std::string args;
    int x, y, w, h;  // expected data window
  };
  // pbrt's rule: pixel edges at ceil(fraction * resolution) -> 101 * 0.3 = 30.3 -> 31.
  const Case cases[] = {{"--crop 0 0.3 0 0.5", 0, 0, 31, 34},
                        {"--crop 0.3 1 0.5 1", 31, 34, 70, 33},
                        {"--pixel-bounds 7 20 60 67", 7, 60, 13, 7},
                        {"--pixel-bounds 100 101 0 1", 100, 0, 1, 1}};
  int i = 0;
  for (const Case& c : cases) {
    const std::string out = "part" + std::to_string(i++) + ".exr";
    const auto r = renderPart(out, c.args);
    ASSERT_EQ(r.exitCode, 0) << c.args << ": " << r.err;
    const test::ExrImage part = readExr(file(out));
    ASSERT_TRUE(part.ok);
    EXPECT_EQ(part.spec.x, c.x) << c.args;
    EXPECT_EQ(part.spec.y, c.y) << c.args;
    EXPECT_EQ(part.spec.width, c.w) << c.args;
    EXPECT_EQ(part.spec.height, c.h) << c.args;
    EXPECT_EQ(part.spec.full_x, 0);
    EXPECT_EQ(part.spec.full_y, 0);
    EXPECT_EQ(part.spec.full_width, 101) << c.args;
    EXPECT_EQ(part.spec.full_height, 67) << c.args;
    EXPECT_EQ(test::differingValues(part, full), 0) << c.args;
  }
}

TEST_F(CropMerge, MergeReassemblesTheFrameBitForBit) {
  ASSERT_EQ(renderPart("full.exr", "").exitCode, 0);
  // Three parts of unequal shapes, given out of order.
  ASSERT_EQ(renderPart("a.exr", "--crop 0 1 0 0.25").exitCode, 0);
  ASSERT_EQ(renderPart("b.exr", "--crop 0 0.6 0.25 1").exitCode, 0);
  ASSERT_EQ(renderPart("c.exr", "--crop 0.6 1 0.25 1").exitCode, 0);
  const auto r =
      runLumina("merge " + file("c.exr") + " " + file("a.exr") + " " + file("b.exr") + " -o " + file("merged.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const test::ExrImage full = readExr(file("full.exr")), merged = readExr(file("merged.exr"));
  ASSERT_TRUE(merged.ok);
  EXPECT_EQ(merged.spec.x, 0);
  EXPECT_EQ(merged.spec.y, 0);
  EXPECT_EQ(merged.spec.width, 101);
  EXPECT_EQ(merged.spec.height, 67);
  // RGBA, Z, N, albedo, object, P, 7 light passes, 2 Cryptomatte layers of 3 RGBA groups.
  EXPECT_EQ(merged.spec.nchannels, 4 + 1 + 3 + 3 + 1 + 3 + 21 + 24);
  for (int c = 0; c < merged.spec.nchannels; ++c)
    EXPECT_EQ(merged.spec.channelformat(c), full.spec.channelformat(c)) << merged.spec.channelnames[size_t(c)];
  EXPECT_EQ(test::differingValues(merged, full), 0);
  // The Cryptomatte metadata and the camera come along: the merged frame keys as the whole one.
  int manifests = 0;
  for (const OIIO::ParamValue& p : full.spec.extra_attribs) {
    const std::string name = p.name().string();
    if (name.rfind("cryptomatte/", 0) != 0 && name != "worldToNDC") continue;
    const OIIO::ParamValue* m = merged.spec.find_attribute(name);
    ASSERT_NE(m, nullptr) << name;
    EXPECT_EQ(m->get_string(), p.get_string()) << name;
    manifests += name.find("/manifest") != std::string::npos;
  }
  EXPECT_EQ(manifests, 2);
}

TEST_F(CropMerge, MergeRefusesOverlapsGapsAndMismatchedParts) {
  ASSERT_EQ(renderPart("left.exr", "--crop 0 0.5 0 1").exitCode, 0);
  ASSERT_EQ(renderPart("right.exr", "--crop 0.5 1 0 1").exitCode, 0);
  ASSERT_EQ(renderPart("wide.exr", "--crop 0.4 1 0 1").exitCode, 0);
  ASSERT_EQ(renderPart("plain.exr", "--crop 0.5 1 0 1", "depth").exitCode, 0);
  ASSERT_EQ(runLumina("render scenes/showcase.json -q --width 80 --height 67 --spp 2 --aov all --crop 0.5 1 0 1 -o " +
                      file("other-frame.exr"))
                .exitCode,
            0);
  struct Case {
    std::string parts, message;
  };
  const Case cases[] = {{"left.exr wide.exr", "overlaps"},
                        {"left.exr", "is in none"},
                        {"left.exr plain.exr", "channels"},
                        {"left.exr other-frame.exr", "frame is 80x67"},
                        {"left.exr missing.exr", "cannot read"}};
  for (const Case& c : cases) {
    std::string args = "merge";
    std::stringstream names(c.parts);
    for (std::string n; names >> n;) args += " " + file(n);
    const auto r = runLumina(args + " -o " + file("merged.exr"));
    EXPECT_EQ(r.exitCode, 2) << c.parts;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.parts << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(file("merged.exr"))) << c.parts;
  }
  // The good pair still merges.
  EXPECT_EQ(runLumina("merge " + file("left.exr") + " " + file("right.exr") + " -o " + file("merged.exr")).exitCode, 0);
}

TEST_F(CropMerge, BadCropWindowsAreRefusedBeforeRendering) {
  for (const char* w : {"--crop 0 1.5 0 1", "--crop 0.5 0.2 0 1", "--crop 0.5 0.5 0 1", "--pixel-bounds 0 102 0 10",
                        "--pixel-bounds 5 5 0 10", "--pixel-bounds 0 10 60 70"}) {
    const auto r = renderPart("x.exr", w);
    EXPECT_EQ(r.exitCode, 2) << w;
    EXPECT_NE(r.err.find(std::string(w).substr(0, std::string(w).find(' '))), std::string::npos) << w << ": " << r.err;
    EXPECT_FALSE(fs::exists(file("x.exr"))) << w;
  }
  // Both at once is a usage error.
  EXPECT_NE(renderPart("x.exr", "--crop 0 1 0 1 --pixel-bounds 0 10 0 10").exitCode, 0);
}

}  // namespace
}  // namespace lumina
