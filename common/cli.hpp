// Command-line parsing shared by the executables: CLI11, with every parse error reported as
// exit code 2 (bad input), like a bad scenario.
#pragma once

#include <CLI/CLI.hpp>

#include <optional>

#include "common/process.hpp"

namespace vantage::process {

/// Parses; returns the exit code to leave with (0 for --help, 2 for an error), or nullopt to go on.
inline std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }
  return std::nullopt;
}

}  // namespace vantage::process
