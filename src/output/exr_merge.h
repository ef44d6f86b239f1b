#pragma once
// Assembles crop renders (--crop / --pixel-bounds parts of one frame) into one EXR of
// the whole frame, every channel as stored, for render farms that split a frame into
// tasks.
#include <string>
#include <vector>

namespace lumina {

struct MergeSummary {
  int width = 0, height = 0;
  size_t channels = 0, parts = 0;
};

// Throws InputError (naming the part) for a part that is not an EXR of the same frame
// and channels as the first, parts that overlap, and pixels no part covers. Writes the
// output atomically; nothing is written when anything is wrong.
MergeSummary mergeExrParts(const std::vector<std::string>& parts, const std::string& output);

}  // namespace lumina
