#pragma once
// One function per subcommand; each registers its options on the CLI11 app and returns
// the code to run once parsing succeeded.
#include <CLI/CLI.hpp>
#include <functional>

namespace lumina {

using Command = std::function<int()>;

Command addRenderCommand(CLI::App& app);
Command addInfoCommand(CLI::App& app);
Command addCheckCommand(CLI::App& app);

// Runs `body`, turning every error into one line on stderr and a non-zero exit code.
int runReportingErrors(const std::function<int()>& body);

}  // namespace lumina
