// The command line as a user meets it: help, errors, outputs, the summary.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>

#include "support/run_cli.h"
#include "support/temp_dir.h"

namespace lumina {
namespace {

namespace fs = std::filesystem;
using test::runLumina;

class Cli : public test::TempDirTest {};

TEST_F(Cli, HelpListsEveryRenderOption) {
  const auto top = runLumina("--help");
  EXPECT_EQ(top.exitCode, 0);
  EXPECT_NE(top.out.find("render"), std::string::npos);
  EXPECT_NE(top.out.find("info"), std::string::npos);
  const auto r = runLumina("render --help");
  EXPECT_EQ(r.exitCode, 0);
  for (const char* opt : {"--output", "--preview", "--float", "--width", "--height", "--spp", "--max-depth",
                          "--threads", "--aov", "--quiet", "--stats-json", "--tile-size"})
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt;
}

TEST_F(Cli, RendersAnExrWithPreviewAovsAndStats) {
  const auto r =
      runLumina("render scenes/fig3-blinn-phong.json --width 64 --height 48 -o " + file("a.exr") + " --preview " +
                file("a.png") + " --aov depth,normal,albedo,object --stats-json " + file("s.json"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto in = OIIO::ImageInput::open(file("a.exr"));
  ASSERT_TRUE(in);
  EXPECT_EQ(in->spec().width, 64);
  EXPECT_EQ(in->spec().nchannels, 12);
  EXPECT_TRUE(fs::exists(file("a.png")));
  const nlohmann::json j = nlohmann::json::parse(test::slurp(file("s.json")));
  for (const char* key : {"load_seconds", "build_seconds", "film_seconds", "render_seconds", "rays", "mrays_per_second",
                          "peak_rss_bytes"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["rays"]["primary"].get<int>(), 64 * 48 * 4);
  for (const char* kind : {"shadow", "reflection", "refraction"}) EXPECT_TRUE(j["rays"].contains(kind)) << kind;
  EXPECT_GT(j["peak_rss_bytes"].get<double>(), 0);
  // The summary names the same figures.
  for (const char* word :
       {"triangles", "load", "BVH build", "film", "render", "primary", "shadow", "Mrays/s", "peak memory"})
    EXPECT_NE(r.out.find(word), std::string::npos) << word;
  // The film line gives the planes' size: 64x48 pixels of 12 floats (RGBA and the AOVs).
  EXPECT_NE(r.out.find("(0.1 MB)"), std::string::npos) << r.out;
}

// An adaptive render's summary gives its range of samples, not the cap as if every pixel
// took it (the samples line below says what they took).
TEST_F(Cli, TheSummaryOfAnAdaptiveRenderGivesItsRange) {
  const auto r = runLumina("render scenes/fig3-blinn-phong.json --width 32 --height 24 --spp 64 --min-spp 4 "
                           "--target-error 0.05 -o " +
                           file("a.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("(32x24, 4-64 spp adaptive,"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("samples      adaptive to error 0.05"), std::string::npos) << r.out;
}

TEST_F(Cli, TheBvhQualityIsChosenByTheFrameAndReported) {
  const auto quality = [&](const std::string& args) {
    const auto r = runLumina("render scenes/models/bunny.obj -q -o " + file("q.exr") + " --stats-json " +
                             file("q.json") + " " + args);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return nlohmann::json::parse(test::slurp(file("q.json")))["bvh_quality"].get<std::string>();
  };
  EXPECT_EQ(quality("--width 32 --height 24"), "low");        // 2,304 rays for 69k triangles
  EXPECT_EQ(quality("--width 1024 --height 768"), "medium");  // 2.4M rays
  EXPECT_EQ(quality("--width 32 --height 24 --bvh-quality medium"), "medium");
  EXPECT_EQ(quality("--width 1024 --height 768 --bvh-quality low"), "low");
  EXPECT_EQ(quality("--width 32 --height 24 --intersector reference"), "reference");  // no Embree BVH
}

TEST_F(Cli, BareObjRendersWithItsMtl) {
  const auto r = runLumina("render tests/data/obj-edge-cases/cube.obj --width 32 --height 24 -q -o " + file("c.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(r.out.empty());  // --quiet
  EXPECT_TRUE(fs::exists(file("c.exr")));
}

TEST_F(Cli, InfoShowsStatisticsAndStages) {
  const auto r = runLumina("info scenes/fig5-reflection.json");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("spheres             2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("reflection rays     on"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("refraction rays     off"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("AOV buffers         off"), std::string::npos) << r.out;
}

TEST_F(Cli, BadInputIsOneLineAndANonZeroExitAndNothingIsWritten) {
  const std::string out = file("out.exr");
  struct Case {
    std::string scene, expect;
  };
  const Case cases[] = {
      {write("bad.json", "{\"objects\": [}"), "bad.json:1: malformed JSON"},
      {write("neg.json", R"({"objects":[{"type":"sphere","radius":-2}]})"), "/objects/0/radius"},
      {write("type.json", R"({"objects":[{"type":"torus"}]})"), "unknown object type"},
      {file("missing.json"), "cannot open file"},
      {write("empty.obj", ""), "no usable geometry"},
      {"tests/data/obj-edge-cases/test-nan.obj", "test-nan.obj:12"},
      {write("huge.json", R"({"camera":{"width":32768,"height":32768},"objects":[{"type":"sphere"}]})"), "too large"},
  };
  for (const Case& c : cases) {
    const auto r = runLumina("render '" + c.scene + "' -o " + out);
    EXPECT_NE(r.exitCode, 0) << c.scene;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.scene;
  }
}

TEST_F(Cli, AFailedRenderLeavesAnExistingOutputUntouched) {
  const std::string out = file("good.exr");
  ASSERT_EQ(runLumina("render scenes/fig1-flat-sphere.json -q -o " + out).exitCode, 0);
  const auto size = fs::file_size(out);
  const auto mtime = fs::last_write_time(out);
  const auto r = runLumina("render '" + write("bad.json", "{") + "' -o " + out);
  EXPECT_NE(r.exitCode, 0);
  EXPECT_EQ(fs::file_size(out), size);
  EXPECT_EQ(fs::last_write_time(out), mtime);
  EXPECT_EQ(entries(), 2u);  // good.exr and bad.json: no temporary left behind
}

TEST_F(Cli, BadOutputPathsAreRefusedBeforeRendering) {
  for (const std::string& out : {file("x.tiff"), file("no/such/dir/x.exr"), dir.string()}) {
    const auto r = runLumina("render scenes/fig1-flat-sphere.json -o '" + out + "'");
    EXPECT_NE(r.exitCode, 0) << out;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  const auto aovPng = runLumina("render scenes/fig1-flat-sphere.json --aov depth -o " + file("x.png"));
  EXPECT_NE(aovPng.exitCode, 0);
  EXPECT_NE(aovPng.err.find("AOVs need an .exr"), std::string::npos);
  const auto badAov = runLumina("render scenes/fig1-flat-sphere.json --aov colour -o " + file("x.exr"));
  EXPECT_NE(badAov.exitCode, 0);
  EXPECT_NE(badAov.err.find("unknown AOV"), std::string::npos);
}

TEST_F(Cli, InterruptStopsTheRenderAndWritesNothing) {
  for (const char* sig : {"INT", "TERM"}) {
    const std::string out = file("slow.exr");
    // A render that takes far longer than the one second we wait.
    const std::string cmd = std::string("cd '") + LUMINA_SOURCE_DIR + "' && ('" + LUMINA_BINARY +
                            "' render scenes/showcase.json --spp 1024 -q -o '" + out + "' 2>'" + file("err") +
                            "' & pid=$!; sleep 1; kill -" + sig + " $pid; wait $pid; echo $? >'" + file("rc") + "')";
    const auto start = std::chrono::steady_clock::now();
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const int rc = std::stoi(test::slurp(file("rc")));
    EXPECT_EQ(rc, std::string(sig) == "INT" ? 130 : 143);
    EXPECT_LT(seconds, 5.0);  // stopped within a tile or two of the signal, not at the end
    EXPECT_FALSE(fs::exists(out));
    EXPECT_NE(test::slurp(file("err")).find("interrupted"), std::string::npos);
  }
}

TEST_F(Cli, ProgressBarOnlyOnATerminal) {
  // A render of two to three seconds (the bar shows after one: ProgressBar's
  // kShowAfterSeconds); `script` gives it a pseudo-terminal as stderr.
  const std::string args = "render scenes/showcase.json --spp 32 --threads 1 -o " + file("p.exr");
  const std::string cmd = std::string("cd '") + LUMINA_SOURCE_DIR + "' && script -qec \"'" + LUMINA_BINARY + "' " +
                          args + "\" /dev/null >'" + file("tty") + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string tty = test::slurp(file("tty"));
  EXPECT_NE(tty.find("render ["), std::string::npos) << tty;
  EXPECT_NE(tty.find("ETA"), std::string::npos);
  EXPECT_NE(tty.find("130/130 100.0%"), std::string::npos);  // 800x600 in 64-pixel tiles: 13 x 10
  const auto piped = runLumina(args);
  ASSERT_EQ(piped.exitCode, 0);
  EXPECT_EQ(piped.err.find("ETA"), std::string::npos);
}

TEST_F(Cli, CheckReportsAgreementAsTableAndJson) {
  const auto r = runLumina("check scenes/fig5-reflection.json --rays 5000 --width 80 --height 60 --json " +
                           file("c.json") + " --diff " + file("d.png"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const char* word : {"hit agreement", "prim agreement", "unexplained", "PSNR", "99.9th pct"})
    EXPECT_NE(r.out.find(word), std::string::npos) << word;
  const nlohmann::json j = nlohmann::json::parse(test::slurp(file("c.json")));
  EXPECT_EQ(j["unexplained"].get<int>(), 0);
  EXPECT_GE(j["hit_agreement"].get<double>(), 0.9999);
  EXPECT_GT(j["rays"].get<int>(), 5000);  // random rays plus the render's own
  EXPECT_TRUE(j["by_kind"].contains("reflection"));
  auto png = OIIO::ImageInput::open(file("d.png"));
  ASSERT_TRUE(png);
  EXPECT_EQ(png->spec().width, 80);
}

TEST_F(Cli, RendersThroughEveryIntersector) {
  for (const char* name : {"embree", "reference", "reference-float"}) {
    const auto r = runLumina(std::string("render scenes/fig4-shadows.json -q --width 40 --height 30 --intersector ") +
                             name + " -o " + file(std::string(name) + ".exr"));
    EXPECT_EQ(r.exitCode, 0) << name << r.err;
  }
  const auto bad = runLumina("render scenes/fig4-shadows.json --intersector optix -o " + file("x.exr"));
  EXPECT_NE(bad.exitCode, 0);
}

TEST_F(Cli, ReferenceImageGivesMseAndPsnr) {
  const std::string ref = file("ref.exr");
  // Full float, so that the same render read back is exactly itself; a 1-spp one is not.
  ASSERT_EQ(runLumina("render scenes/fig3-blinn-phong.json -q --float --spp 16 -o " + ref).exitCode, 0);
  const auto same = runLumina("render scenes/fig3-blinn-phong.json --spp 16 -o " + file("a.exr") +
                              " --reference-image " + ref + " --stats-json " + file("a.json"));
  ASSERT_EQ(same.exitCode, 0) << same.err;
  EXPECT_NE(same.out.find("PSNR inf dB"), std::string::npos) << same.out;
  const auto one = runLumina("render scenes/fig3-blinn-phong.json --spp 1 -q -o " + file("b.exr") +
                             " --reference-image " + ref + " --stats-json " + file("b.json"));
  ASSERT_EQ(one.exitCode, 0) << one.err;
  const nlohmann::json j = nlohmann::json::parse(test::slurp(file("b.json")));
  EXPECT_GT(j["reference_image"]["mse"].get<double>(), 0.0);
  EXPECT_GT(j["reference_image"]["psnr"].get<double>(), 20.0);
  EXPECT_LT(j["reference_image"]["psnr"].get<double>(), 80.0);
  const auto wrongSize =
      runLumina("render scenes/fig3-blinn-phong.json --width 10 -o " + file("c.exr") + " --reference-image " + ref);
  EXPECT_NE(wrongSize.exitCode, 0);
  EXPECT_FALSE(fs::exists(file("c.exr")));
}

// A render to EXR and PNG must not load OpenImageIO (about 260 libraries, half a second
// of start-up); a JPEG preview does, through the module, and still works.
TEST_F(Cli, OpenImageIOIsLoadedOnlyByRunsThatNeedIt) {
  const std::string args = "render scenes/fig2-triangle.json --width 16 --height 16 -q -o " + file("a.exr");
  const auto plain =
      test::runCommand("LD_DEBUG=libs " + std::string(LUMINA_BINARY) + " " + args + " --preview " + file("a.png"));
  ASSERT_EQ(plain.exitCode, 0) << plain.err;
  EXPECT_NE(plain.err.find("libOpenEXR"), std::string::npos);  // the probe itself works
  EXPECT_EQ(plain.err.find("libOpenImageIO"), std::string::npos);
  const auto jpeg =
      test::runCommand("LD_DEBUG=libs " + std::string(LUMINA_BINARY) + " " + args + " --preview " + file("a.jpg"));
  ASSERT_EQ(jpeg.exitCode, 0) << jpeg.err;
  EXPECT_NE(jpeg.err.find("libOpenImageIO"), std::string::npos);
  auto in = OIIO::ImageInput::open(file("a.jpg"));
  ASSERT_TRUE(in);
  EXPECT_EQ(in->spec().width, 16);
}

// Without the module, EXR and PNG still work, and a JPEG output is refused before the
// render with one line naming the file and where the module was looked for.
TEST_F(Cli, AMissingOpenImageIOModuleStopsOnlyTheRunsThatNeedIt) {
  const std::string env = "LUMINA_MODULE_DIR=" + file("no-modules-here") + " ";
  const std::string args = " render scenes/fig2-triangle.json --width 16 --height 16 -q -o ";
  const auto png = test::runCommand(env + LUMINA_BINARY + args + file("a.exr") + " --preview " + file("a.png"));
  EXPECT_EQ(png.exitCode, 0) << png.err;
  const auto jpeg = test::runCommand(env + LUMINA_BINARY + args + file("b.jpg"));
  EXPECT_EQ(jpeg.exitCode, 2);
  EXPECT_NE(jpeg.err.find("b.jpg"), std::string::npos) << jpeg.err;
  EXPECT_NE(jpeg.err.find("lumina-oiio.so not found"), std::string::npos) << jpeg.err;
  EXPECT_EQ(std::count(jpeg.err.begin(), jpeg.err.end(), '\n'), 1) << jpeg.err;
  EXPECT_FALSE(fs::exists(file("b.jpg")));
}

TEST_F(Cli, CompressionIsChosenByName) {
  const std::string base = "render scenes/fig2-triangle.json --width 32 --height 24 -q -o ";
  const auto dwaa = runLumina(base + file("d.exr") + " --compression dwaa --stats-json " + file("d.json"));
  ASSERT_EQ(dwaa.exitCode, 0) << dwaa.err;
  auto in = OIIO::ImageInput::open(file("d.exr"));
  ASSERT_TRUE(in);
  EXPECT_EQ(in->spec().get_string_attribute("compression"), "dwaa");
  EXPECT_EQ(nlohmann::json::parse(test::slurp(file("d.json")))["compression"], "dwaa");
  EXPECT_NE(runLumina(base + file("x.exr") + " --zip-level 0").exitCode, 0);
  const auto bad = runLumina(base + file("x.exr") + " --compression zip9");
  EXPECT_NE(bad.exitCode, 0);
  EXPECT_NE(bad.err.find("--compression"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(file("x.exr")));
}

}  // namespace
}  // namespace lumina
