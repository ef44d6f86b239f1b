#include <CLI/CLI.hpp>

#include "app/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"Lumina: a Whitted ray tracer on Embree. Renders JSON scenes or bare .obj files to HDR EXR."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "lumina 0.1.0");
  const lumina::Command render = lumina::addRenderCommand(app);
  const lumina::Command info = lumina::addInfoCommand(app);
  const lumina::Command check = lumina::addCheckCommand(app);
  CLI11_PARSE(app, argc, argv);
  if (app.got_subcommand("render")) return lumina::runReportingErrors(render);
  if (app.got_subcommand("info")) return lumina::runReportingErrors(info);
  if (app.got_subcommand("check")) return lumina::runReportingErrors(check);
  return 1;
}
