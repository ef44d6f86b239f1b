#pragma once
// What tools/bench and tools/bench --mpi share: child processes timed from outside.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "util/stats.h"

namespace lumina::bench {

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

inline std::string sh(const std::string& cmd) {
  std::string out;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

struct ProcessResult {
  int status = -1;
  double seconds = 0;
  uint64_t peakRss = 0;
  std::string output;
};

// Runs argv as a child process; wall time and the child's own peak RSS (wait4).
inline ProcessResult runProcess(const std::vector<std::string>& argv) {
  const std::string log =
      (std::filesystem::temp_directory_path() / ("lumina-bench-" + std::to_string(getpid()) + ".log")).string();
  std::vector<char*> cargv;
  for (const std::string& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  const Stopwatch clock;
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execvp(cargv[0], cargv.data());
    _exit(127);
  }
  ProcessResult r;
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  r.seconds = clock.seconds();
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.peakRss = uint64_t(ru.ru_maxrss) * 1024u;
  std::ifstream in(log);
  std::stringstream s;
  s << in.rdbuf();
  r.output = s.str();
  std::filesystem::remove(log);
  return r;
}

}  // namespace lumina::bench
