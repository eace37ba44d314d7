// Command-line parsing shared by the executables: CLI11, with every parse error reported as
// exit code 2 (bad input), like a bad scenario.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>

#include "common/process.hpp"

namespace vantage::process {

/// The project's version (CMakeLists.txt, project(VERSION), the one place it is written).
inline constexpr const char* kVersion = VANTAGE_VERSION;

/// Parses; returns the exit code to leave with (0 for --help and --version, 2 for an error), or
/// nullopt to go on. Every executable gets `--version` ("vantage X.Y.Z") here, and its help the
/// defaults of its options.
inline std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv) {
  if (app.get_version_ptr() == nullptr)
    app.set_version_flag("--version", std::string("vantage ") + kVersion);
  // --help shows each option's default: the value it holds before parsing (flags excepted).
  for (CLI::Option* opt : app.get_options()) {
    if (opt->get_expected_min() > 0 && opt->get_expected_max() == 1 &&
        opt->get_default_str().empty() && !opt->get_required()) {
      opt->capture_default_str();
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }
  return std::nullopt;
}

}  // namespace vantage::process
