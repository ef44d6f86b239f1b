#include <cstdio>

#include "app/commands.h"
#include "output/exr_merge.h"

namespace lumina {

namespace {
struct MergeArgs {
  std::vector<std::string> parts;
  std::string output;
  bool quiet = false;
};
}  // namespace

Command addMergeCommand(CLI::App& app) {
  auto a = std::make_shared<MergeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "merge", "Assemble crop renders (--crop / --pixel-bounds EXRs of one frame) into the whole frame");
  cmd->add_option("parts", a->parts, "Part EXRs; together they must cover the frame exactly once")->required();
  cmd->add_option("-o,--output", a->output, "Merged EXR (every channel of the parts, as stored)")->required();
  cmd->add_flag("-q,--quiet", a->quiet, "No summary");
  return [a]() {
    const MergeSummary s = mergeExrParts(a->parts, a->output);
    if (!a->quiet)
      std::printf("merged       %zu parts into %dx%d, %zu channels\nwrote        %s\n", s.parts, s.width, s.height,
                  s.channels, a->output.c_str());
    return 0;
  };
}

}  // namespace lumina
