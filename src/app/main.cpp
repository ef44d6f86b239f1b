#include <CLI/CLI.hpp>

#include <csignal>
#include <optional>
#include <sstream>

#include "app/commands.h"
#include "util/interrupt.h"
#include "util/stats.h"

int main(int argc, char** argv) {
  // Past a file-size limit (ulimit -f) a write must fail with EFBIG and be reported like
  // a full disk, not kill the process with SIGXFSZ and leave a temporary file behind.
  std::signal(SIGXFSZ, SIG_IGN);
  // As early as possible: a signal that arrives before the handler is lost to the default
  // action (which, for a background job, is to ignore SIGINT).
  lumina::InterruptFlag::install();
  lumina::keepLargeAllocationsInTheirOwnMappings();
  std::optional<lumina::Cluster> cluster;
  if (const int code = lumina::runReportingErrors([&] {
        cluster.emplace(argc, argv);
        return 0;
      }))
    return code;
  CLI::App app{"Lumina: a Whitted ray tracer on Embree. Renders JSON scenes or bare .obj files to HDR EXR."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("lumina ") + LUMINA_VERSION);
  const lumina::Command render = lumina::addRenderCommand(app, *cluster);
  const lumina::Command info = lumina::addInfoCommand(app);
  const lumina::Command check = lumina::addCheckCommand(app);
  const lumina::Command merge = lumina::addMergeCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Under mpirun every rank parses the same line; one of them says what is wrong.
    if (cluster->isRoot()) return app.exit(e);
    std::ostringstream quiet;
    return app.exit(e, quiet, quiet);
  }
  if (app.got_subcommand("render")) return lumina::runReportingErrors(render);
  if (app.got_subcommand("info")) return lumina::runReportingErrors(info);
  if (app.got_subcommand("check")) return lumina::runReportingErrors(check);
  if (app.got_subcommand("merge")) return lumina::runReportingErrors(merge);
  return 1;
}
