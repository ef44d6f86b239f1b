#pragma once
// printf-style formatting into a std::string, checked by the compiler like printf (the
// tools' tables and commands).
#include <string>

namespace lumina {

[[gnu::format(printf, 1, 2)]] std::string formatted(const char* format, ...);

}  // namespace lumina
