#pragma once
// One function per subcommand; each registers its options on the CLI11 app and returns
// the code to run once parsing succeeded.
#include <CLI/CLI.hpp>

#include <functional>

#include "distributed/cluster.h"

namespace lumina {

using Command = std::function<int()>;

Command addRenderCommand(CLI::App& app, const Cluster& cluster);
Command addInfoCommand(CLI::App& app);
Command addCheckCommand(CLI::App& app);
Command addMergeCommand(CLI::App& app);

// Runs `body`, turning every error into one line on stderr and a non-zero exit code.
int runReportingErrors(const std::function<int()>& body);

// Runs `body` and returns its error as the one line and exit code runReportingErrors
// would give (an empty message when it succeeded).
Cluster::Failure failureOf(const std::function<void()>& body);

}  // namespace lumina
