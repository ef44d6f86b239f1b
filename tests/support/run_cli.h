#pragma once
// Runs the lumina binary as a user would, capturing its exit code and output.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace lumina::test {

struct CliResult {
  int exitCode;
  std::string out, err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs a shell command line from the source folder.
inline CliResult runCommand(const std::string& line) {
  const std::string base =
      (std::filesystem::temp_directory_path() / ("lumina-cli-" + std::to_string(::getpid()))).string();
  const std::string cmd =
      std::string("cd '") + LUMINA_SOURCE_DIR + "' && " + line + " >'" + base + ".out' 2>'" + base + ".err' </dev/null";
  const int status = std::system(cmd.c_str());
  CliResult r{WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), slurp(base + ".out"),
              slurp(base + ".err")};
  std::filesystem::remove(base + ".out");
  std::filesystem::remove(base + ".err");
  return r;
}

inline CliResult runLumina(const std::string& args) {
  return runCommand(std::string("'") + LUMINA_BINARY + "' " + args);
}

}  // namespace lumina::test
