// Faults a renderer in a pipeline must survive: outputs that cannot be written, signals,
// runaway scenes, scenes too big for the machine. Each must end in one clear line, a
// non-zero exit, no temporary file, and any existing good output untouched.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/mount.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "render/memory_estimate.h"
#include "support/run_cli.h"
#include "support/temp_dir.h"

namespace lumina {
namespace {

namespace fs = std::filesystem;
using test::runLumina;

class Faults : public test::TempDirTest {
 protected:
  // Mounts a tmpfs on a subfolder (root only); false when this machine does not allow it.
  bool mountTmpfs(const std::string& name, const std::string& options) {
    mounted = file(name);
    fs::create_directories(mounted);
    if (::mount("tmpfs", mounted.c_str(), "tmpfs", 0, options.c_str()) == 0) return true;
    mounted.clear();
    return false;
  }
  void TearDown() override {
    if (!mounted.empty()) ::umount(mounted.c_str());
    TempDirTest::TearDown();
  }
  size_t entriesIn(const std::string& folder) const {
    return size_t(std::distance(fs::directory_iterator(folder), fs::directory_iterator()));
  }
  std::string mounted;
};

const std::string kGood = "a good image from an earlier render";

// The output and its folder after a failed write: only the old file, as it was.
void expectOldOutputAlone(const std::string& out, size_t entries) {
  EXPECT_EQ(test::slurp(out), kGood);
  EXPECT_EQ(entries, 1u) << "a temporary file was left beside " << out;
}

TEST_F(Faults, AFullDiskIsOneLineAndLeavesTheOldOutput) {
  if (!mountTmpfs("full", "size=64k")) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const std::string out = mounted + "/out.exr";
  std::ofstream(out) << kGood;
  const auto r = runLumina("render scenes/showcase.json -q --aov all -o " + out);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("out.exr: cannot write"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  expectOldOutputAlone(out, entriesIn(mounted));
}

TEST_F(Faults, AFileSizeLimitIsAWriteErrorNotASignal) {
  // ulimit -f: without SIGXFSZ ignored, the kernel would kill the writer mid-file.
  const std::string out = file("out.exr");
  std::ofstream(out) << kGood;
  const auto r = test::runCommand("prlimit --fsize=20000 '" + std::string(LUMINA_BINARY) +
                                  "' render scenes/showcase.json -q --aov all -o " + out);
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_NE(r.err.find("cannot write"), std::string::npos) << r.err;
  expectOldOutputAlone(out, entries());
}

TEST_F(Faults, AReadOnlyFolderIsRefusedBeforeRendering) {
  std::string folder = file("ro");
  if (::geteuid() == 0) {
    // Root writes through permission bits; only a read-only mount stops it.
    if (!mountTmpfs("ro", "ro,size=64k")) GTEST_SKIP() << "cannot mount a read-only tmpfs here";
  } else {
    fs::create_directories(folder);
    fs::permissions(folder, fs::perms::owner_read | fs::perms::owner_exec);
  }
  const auto start = std::chrono::steady_clock::now();
  const auto r = runLumina("render scenes/showcase.json --spp 64 -o " + folder + "/out.exr");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("is not writable"), std::string::npos) << r.err;
  EXPECT_LT(seconds, 5.0) << "refused only after rendering";  // 64 spp alone takes far longer
  EXPECT_EQ(entriesIn(folder), 0u);
  if (::geteuid() != 0) fs::permissions(folder, fs::perms::owner_all);
}

TEST_F(Faults, StatsJsonPathsAreCheckedBeforeRendering) {
  for (const std::string& stats : {dir.string(), file("no/such/s.json")}) {
    const auto r = runLumina("render scenes/fig1-flat-sphere.json -q -o " + file("a.exr") + " --stats-json " + stats);
    EXPECT_EQ(r.exitCode, 2) << stats;
    EXPECT_FALSE(fs::exists(file("a.exr"))) << stats;
  }
}

// Starts a render of the showcase in the background; returns its pid.
int startSlowRender(const std::string& extra, const std::string& errFile) {
  const std::string cmd = "cd '" + std::string(LUMINA_SOURCE_DIR) + "' && '" + LUMINA_BINARY +
                          "' render scenes/showcase.json -q " + extra + " 2>'" + errFile + "' & echo $!";
  FILE* p = popen(cmd.c_str(), "r");
  int pid = 0;
  if (p) {
    if (fscanf(p, "%d", &pid) != 1) pid = 0;
    pclose(p);
  }
  return pid;
}

// Waits for a process that is not our child to end; returns seconds waited, or -1.
double waitGone(int pid, double limit) {
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // A zombie still answers kill(0); /proc/PID/stat's state 'Z' means it has exited.
    const std::string stat = test::slurp("/proc/" + std::to_string(pid) + "/stat");
    if (stat.empty() || stat.find(") Z") != std::string::npos) return s;
    if (s > limit) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

TEST_F(Faults, ASignalStopsWithinASecondAndKeepsTheOldOutput) {
  for (const int sig : {SIGINT, SIGTERM}) {
    const std::string out = file("out.exr");
    std::ofstream(out) << kGood;
    const int pid = startSlowRender("--spp 4096 -o " + out, file("err"));
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    ::kill(pid, sig);
    const double stopped = waitGone(pid, 10.0);
    ASSERT_GE(stopped, 0.0) << "still running 10 s after the signal";
    EXPECT_LT(stopped, 1.0);
    EXPECT_NE(test::slurp(file("err")).find("no output written"), std::string::npos) << test::slurp(file("err"));
    EXPECT_EQ(test::slurp(out), kGood);
    EXPECT_EQ(entries(), 2u);  // out.exr and err: no temporary
  }
}

// The "finished" channel of a partial EXR: how many pixels are finished, and whether
// every unfinished one is transparent black.
struct PartialContents {
  bool ok = false;
  size_t finished = 0, pixels = 0, unfinishedNotBlack = 0;
  std::string note;
};

PartialContents readPartial(const std::string& path) {
  PartialContents c;
  auto in = OIIO::ImageInput::open(path);
  if (!in) return c;
  const OIIO::ImageSpec& spec = in->spec();
  const int mask = spec.channelindex("finished");
  if (mask < 0 || spec.nchannels < 5) return c;
  std::vector<float> px(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data())) return c;
  c.note = spec.get_string_attribute("lumina:partial");
  c.pixels = size_t(spec.width) * size_t(spec.height);
  for (size_t i = 0; i < c.pixels; ++i) {
    const float* p = &px[i * size_t(spec.nchannels)];
    if (p[mask] == 1.f)
      ++c.finished;
    else if (p[0] != 0.f || p[1] != 0.f || p[2] != 0.f || p[3] != 0.f)
      ++c.unfinishedNotBlack;
  }
  c.ok = true;
  return c;
}

TEST_F(Faults, PartialWritesTheFinishedTilesWhenInterrupted) {
  const std::string out = file("out.exr");
  const int pid = startSlowRender("--spp 1024 --partial -o " + out, file("err"));
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  ::kill(pid, SIGINT);
  ASSERT_GE(waitGone(pid, 10.0), 0.0);
  EXPECT_NE(test::slurp(file("err")).find("(--partial)"), std::string::npos) << test::slurp(file("err"));
  const PartialContents c = readPartial(out);
  ASSERT_TRUE(c.ok) << "no valid partial EXR";
  EXPECT_GT(c.finished, 0u);
  EXPECT_LT(c.finished, c.pixels);
  EXPECT_EQ(c.finished % (32 * 32), 0u) << "whole tiles only (800x600 has no partial edge tiles at the top)";
  EXPECT_EQ(c.unfinishedNotBlack, 0u);
  EXPECT_NE(c.note.find("tiles finished"), std::string::npos);
  EXPECT_EQ(entries(), 2u);
}

TEST_F(Faults, PartialEveryCheckpointsWhileRendering) {
  const std::string out = file("out.exr");
  const int pid = startSlowRender("--spp 1024 --partial-every 0.5 -o " + out, file("err"));
  ASSERT_GT(pid, 0);
  // Checkpoints appear while the render runs, and grow.
  size_t first = 0, later = 0;
  for (int i = 0; i < 100 && first == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (fs::exists(out)) first = readPartial(out).finished;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  later = readPartial(out).finished;
  ::kill(pid, SIGTERM);
  ASSERT_GE(waitGone(pid, 10.0), 0.0);
  EXPECT_GT(first, 0u) << "no checkpoint within 10 s";
  EXPECT_GT(later, first);
  EXPECT_TRUE(readPartial(out).ok);
}

TEST_F(Faults, FacingMirrorsWithDepth1000FinishWithinTheDepthCap) {
  // Two parallel mirrors with the camera between them, wide enough that no ray of the
  // 30-degree view drifts off them in 64 bounces: every camera ray bounces until the
  // depth cap, so the cap is all that bounds the work.
  const std::string scene = write("mirrors.json", R"({
    "camera": {"position": [0, 0, 0], "look_at": [0, 0, -1], "fov": 30, "width": 40, "height": 30},
    "render": {"spp": 1, "max_depth": 1000},
    "materials": {"mirror": {"diffuse": [0.1, 0.1, 0.1], "reflect": 1.0}},
    "objects": [
      {"type": "quad", "vertices": [[-5e3, -5e3, -5], [5e3, -5e3, -5], [5e3, 5e3, -5], [-5e3, 5e3, -5]], "material": "mirror"},
      {"type": "quad", "vertices": [[-5e3, -5e3, 5], [-5e3, 5e3, 5], [5e3, 5e3, 5], [5e3, -5e3, 5]], "material": "mirror"}
    ],
    "lights": [{"type": "point", "position": [0, 0, 0], "intensity": 1}]
  })");
  const auto r = runLumina("render " + scene + " -q -o " + file("m.exr") + " --stats-json " + file("s.json"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("64"), std::string::npos) << "the clamp to the cap is not reported: " << r.err;
  const nlohmann::json j = nlohmann::json::parse(test::slurp(file("s.json")));
  const uint64_t pixels = 40 * 30, reflections = j["rays"]["reflection"].get<uint64_t>();
  EXPECT_EQ(reflections, pixels * 64) << "every camera ray should bounce exactly 64 times";
}

TEST_F(Faults, SurfacesThatBothReflectAndTransmitFullyStayBounded) {
  // reflect 1 and transmit 1: every hit would spawn two full-weight rays, 2^64 per camera
  // ray at the depth cap. Sharing the cutoff weight keeps each camera ray's tree under
  // 1 / 1e-4 leaves, so at most 2 x 10^4 secondary rays.
  // Three layers on each side of the camera, so that transmitted rays meet more
  // surfaces and the tree branches at every hit.
  const std::string scene = write("hall.json", R"({
    "camera": {"position": [0, 0, 0], "look_at": [0, 0, -1], "fov": 30, "width": 8, "height": 6},
    "render": {"spp": 1, "max_depth": 64},
    "materials": {"both": {"diffuse": [0.1, 0.1, 0.1], "reflect": 1.0, "transmit": 1.0, "ior": 1.0}},
    "objects": [
      {"type": "quad", "vertices": [[-5e3, -5e3, -5], [5e3, -5e3, -5], [5e3, 5e3, -5], [-5e3, 5e3, -5]], "material": "both"},
      {"type": "quad", "vertices": [[-5e3, -5e3, -6], [5e3, -5e3, -6], [5e3, 5e3, -6], [-5e3, 5e3, -6]], "material": "both"},
      {"type": "quad", "vertices": [[-5e3, -5e3, -7], [5e3, -5e3, -7], [5e3, 5e3, -7], [-5e3, 5e3, -7]], "material": "both"},
      {"type": "quad", "vertices": [[-5e3, -5e3, 5], [-5e3, 5e3, 5], [5e3, 5e3, 5], [5e3, -5e3, 5]], "material": "both"},
      {"type": "quad", "vertices": [[-5e3, -5e3, 6], [-5e3, 5e3, 6], [5e3, 5e3, 6], [5e3, -5e3, 6]], "material": "both"},
      {"type": "quad", "vertices": [[-5e3, -5e3, 7], [-5e3, 5e3, 7], [5e3, 5e3, 7], [5e3, -5e3, 7]], "material": "both"}
    ]
  })");
  const auto r = test::runCommand("timeout 120 '" + std::string(LUMINA_BINARY) + "' render " + scene + " -q -o " +
                                  file("h.exr") + " --stats-json " + file("s.json"));
  ASSERT_EQ(r.exitCode, 0) << "did not finish within 120 s: " << r.err;
  const nlohmann::json j = nlohmann::json::parse(test::slurp(file("s.json")));
  const uint64_t secondary = j["rays"]["reflection"].get<uint64_t>() + j["rays"]["refraction"].get<uint64_t>();
  EXPECT_LE(secondary, 8u * 6u * 20000u);
  EXPECT_GT(secondary, 8u * 6u * 1000u);  // the tree is still explored deeply
}

TEST_F(Faults, AScenePastTheMemoryLimitIsRefusedWithTheEstimate) {
  const std::string out = file("out.exr");
  const auto r = runLumina("render scenes/showcase.json --memory-limit 10M --aov all -o " + out);
  EXPECT_EQ(r.exitCode, 3);
  EXPECT_NE(r.err.find("needs an estimated"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--memory-limit 10.5 MB"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // The same scene fits a generous limit.
  EXPECT_EQ(runLumina("render scenes/showcase.json -q --width 64 --height 48 --memory-limit 4G -o " + out).exitCode, 0);
  EXPECT_NE(runLumina("render scenes/showcase.json -q --memory-limit 12Q -o " + out).err.find("not a size"),
            std::string::npos);
}

TEST_F(Faults, AFilmLargerThanTheMachineIsRefusedInsteadOfKilled) {
  // 32768 x 8192 pixels with every AOV: 12 floats a pixel, twice (film and writer copy).
  const uint64_t film = 32768ull * 8192ull * 12 * 4 * 2;
  const uint64_t available = availableMemoryBytes();
  if (available == 0 || available > film)
    GTEST_SKIP() << "this machine has room for a " << film / 1000000 << " MB film";
  const auto r =
      runLumina("render scenes/fig1-flat-sphere.json --width 32768 --height 8192 --aov all -o " + file("out.exr"));
  EXPECT_EQ(r.exitCode, 3) << r.err;
  EXPECT_NE(r.err.find("this machine has available"), std::string::npos) << r.err;
  EXPECT_EQ(entries(), 0u);
}

}  // namespace
}  // namespace lumina
