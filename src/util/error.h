#pragma once
// One error type for every bad input: where it is (file, and a line or a JSON path) and
// what is wrong. The CLI prints what() as a single line and exits non-zero.
#include <stdexcept>
#include <string>
#include <vector>

namespace lumina {

class InputError : public std::runtime_error {
 public:
  // where: "scene.json: /objects/2/radius" or "bunny.obj:1234" or just a file name.
  InputError(std::string where, const std::string& message);
  const std::string& where() const { return where_; }

 private:
  std::string where_;
};

// Warnings (unknown keys, skipped triangles) are collected, not printed, by the loaders,
// so that library users and tests decide what to do with them.
struct Warnings {
  std::vector<std::string> lines;
  // Repeats of the same line (one per face naming a missing material, say) are dropped.
  void add(const std::string& where, const std::string& message) {
    std::string line = where + ": warning: " + message;
    for (const std::string& l : lines)
      if (l == line) return;
    lines.push_back(std::move(line));
  }
};

}  // namespace lumina
