// One frame across MPI ranks: the same image as a single process, for any rank count and
// tile assignment; one message and no output when anything goes wrong.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "support/exr_image.h"
#include "support/run_cli.h"
#include "support/temp_dir.h"

namespace lumina {
namespace {

namespace fs = std::filesystem;
using test::readExr;

// Loopback only: shared memory between ranks on this machine. Under the sanitizer build
// the ranks run without LeakSanitizer: OpenMPI leaks from the plugins it dlopens and
// unloads at MPI_Finalize, which LeakSanitizer can only report as "<unknown module>", so
// no suppression can name them (tests/lsan.supp). Everything else in a rank is checked;
// the same render in one process (as every other test runs it) is leak-checked.
const std::string kMpirun =
    "ASAN_OPTIONS=\"$ASAN_OPTIONS:detect_leaks=0\" mpirun --oversubscribe --mca btl self,vader ";

class Mpi : public test::TempDirTest {
 protected:
  void SetUp() override {
#ifndef LUMINA_HAVE_MPI
    GTEST_SKIP() << "lumina was built without MPI (install libopenmpi-dev and openmpi-bin, then rebuild)";
#endif
    if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun is not installed";
    // OpenMPI refuses to run as root unless told twice; CI runs as root.
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    TempDirTest::SetUp();
  }
  test::CliResult mpirun(int ranks, const std::string& args) const {
    return test::runCommand(kMpirun + "-np " + std::to_string(ranks) + " '" + LUMINA_BINARY + "' " + args);
  }
};

const std::string kScene = "render scenes/showcase.json -q --width 96 --height 64 --spp 2 --aov all ";

TEST_F(Mpi, AnyRankCountAndTileAssignmentGivesTheSingleProcessImage) {
  ASSERT_EQ(test::runLumina(kScene + "--threads 1 -o " + file("single.exr")).exitCode, 0);
  const test::ExrImage single = readExr(file("single.exr"));
  ASSERT_TRUE(single.ok);
  struct Case {
    int ranks;
    std::string options;
  };
  // Different tile sizes and thread counts change which rank renders which pixels.
  const Case cases[] = {
      {1, "--threads 2"}, {2, "--threads 1"}, {2, "--threads 2 --tile-size 7"}, {3, "--threads 1 --tile-size 5"}};
  for (const Case& c : cases) {
    const std::string out = file("mpi" + std::to_string(c.ranks) + ".exr");
    const auto r = mpirun(c.ranks, kScene + c.options + " -o " + out);
    ASSERT_EQ(r.exitCode, 0) << c.ranks << " ranks: " << r.err;
    const test::ExrImage image = readExr(out);
    ASSERT_TRUE(image.ok);
    ASSERT_EQ(image.spec.width, single.spec.width);
    ASSERT_EQ(image.spec.height, single.spec.height);
    EXPECT_EQ(test::differingValues(image, single), 0) << c.ranks << " ranks " << c.options;
  }
}

// Adaptive sampling decides per pixel from its own samples: any rank count gives the
// single process's image and samples per pixel.
TEST_F(Mpi, AdaptiveSamplingGivesTheSingleProcessImageOnAnyRankCount) {
  const std::string scene = "render scenes/showcase.json -q --width 96 --height 64 --spp 32 --min-spp 4 "
                            "--target-error 0.05 --aov samples ";
  ASSERT_EQ(test::runLumina(scene + "--threads 1 -o " + file("single.exr")).exitCode, 0);
  const test::ExrImage single = readExr(file("single.exr"));
  ASSERT_TRUE(single.ok);
  for (const std::string& c : {std::string("-np 2 ") + LUMINA_BINARY + " " + scene + "--threads 1 --tile-size 7",
                               std::string("-np 3 ") + LUMINA_BINARY + " " + scene + "--threads 2 --tile-size 12"}) {
    const std::string out = file("mpi.exr");
    const auto r = test::runCommand(kMpirun + c + " -o " + out);
    ASSERT_EQ(r.exitCode, 0) << c << ": " << r.err;
    const test::ExrImage image = readExr(out);
    ASSERT_TRUE(image.ok);
    EXPECT_EQ(test::differingValues(image, single), 0) << c;
  }
}

TEST_F(Mpi, StatsJsonCountsEveryRanksTilesAndBytes) {
  const auto r =
      mpirun(3, kScene + "--threads 1 --tile-size 8 -o " + file("a.exr") + " --stats-json " + file("s.json"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(test::slurp(file("s.json")));
  ASSERT_TRUE(j.contains("ranks"));
  ASSERT_EQ(j["ranks"].size(), 3u);
  uint64_t tiles = 0, rays = 0;
  for (const auto& rank : j["ranks"]) {
    tiles += rank["tiles"].get<uint64_t>();
    rays += rank["rays"].get<uint64_t>();
    const bool root = rank["rank"] == 0;
    if (root) {
      EXPECT_EQ(rank["bytes_sent"].get<uint64_t>(), 0u);
    } else if (rank["tiles"].get<uint64_t>() > 0) {
      EXPECT_GT(rank["bytes_sent"].get<uint64_t>(), 0u);
    }
  }
  EXPECT_EQ(tiles, j["tiles"].get<uint64_t>());  // 12 x 8 tiles, each rendered once
  EXPECT_EQ(tiles, 96u);
  EXPECT_EQ(rays, j["rays"]["total"].get<uint64_t>());
  // 2 spp over 96 x 64 pixels, whichever rank traced them.
  EXPECT_EQ(j["rays"]["primary"].get<uint64_t>(), 96u * 64u * 2u);
}

TEST_F(Mpi, ASceneErrorOnAnyRankEndsTheJobWithOneMessage) {
  std::ofstream(file("bad.json")) << "{\"camera\": {\"width\": -3}}";
  const auto r = mpirun(3, "render " + file("bad.json") + " -o " + file("out.exr"));
  EXPECT_EQ(r.exitCode, 2);
  const std::string needle = "lumina: error:";
  size_t count = 0;
  for (size_t at = r.err.find(needle); at != std::string::npos; at = r.err.find(needle, at + 1)) ++count;
  EXPECT_EQ(count, 1u) << r.err;
  EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
  EXPECT_EQ(entries(), 1u);  // only bad.json: no output, no temporary file
}

TEST_F(Mpi, ARankThatDiesEndsTheJobAndLeavesNoFile) {
  // Long enough (tens of seconds alone) that rank 1 is killed mid-render.
  const std::string out = file("out.exr");
  std::ofstream(out) << "a good image from before";
  const std::string cmd = kMpirun + "-np 2 '" + LUMINA_BINARY +
                          "' render scenes/showcase.json -q --spp 64 --threads 1 -o " + out +
                          " >/dev/null 2>&1 & echo $!";
  FILE* launched = popen(("cd '" + std::string(LUMINA_SOURCE_DIR) + "' && " + cmd).c_str(), "r");
  ASSERT_TRUE(launched);
  int mpirunPid = 0;
  ASSERT_EQ(fscanf(launched, "%d", &mpirunPid), 1);
  pclose(launched);
  // Find rank 1 among mpirun's children by the rank OpenMPI puts in its environment.
  int victim = 0;
  for (int tries = 0; tries < 100 && !victim; ++tries) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    for (const auto& p : fs::directory_iterator("/proc")) {
      const std::string env = test::slurp((p.path() / "environ").string());
      const std::string stat = test::slurp((p.path() / "stat").string());
      if (env.find(std::string("OMPI_COMM_WORLD_RANK=1") + '\0') == std::string::npos) continue;
      // Only a child of this test's mpirun (field 4 of stat is the parent pid).
      std::istringstream s(stat.substr(stat.rfind(')') + 2));
      std::string state;
      int ppid = 0;
      s >> state >> ppid;
      if (ppid == mpirunPid) victim = std::stoi(p.path().filename().string());
    }
  }
  ASSERT_NE(victim, 0) << "rank 1 never started";
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ::kill(victim, SIGKILL);
  int status = 0;
  for (int tries = 0; tries < 300; ++tries) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (::kill(mpirunPid, 0) != 0) break;  // gone (mpirun is not our child, so no waitpid)
  }
  EXPECT_NE(::kill(mpirunPid, 0), 0) << "mpirun did not end after rank 1 died";
  (void)status;
  EXPECT_EQ(test::slurp(out), "a good image from before");
  EXPECT_EQ(entries(), 1u);  // no temporary file beside it
}

}  // namespace
}  // namespace lumina
