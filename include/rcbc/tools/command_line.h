#pragma once
// The tools' command lines, one way for all: CLI11 (--help on every tool, typed options, so
// "3x" is not taken for 3), with the ROS remapping arguments that roslaunch adds (__name:=...,
// __log:=...) left out. Header-only: only programs link CLI11.
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace rcbc::tools {

// Parses argv into `app` without its `name:=value` arguments. Returns -1 when the tool should go
// on, else its exit status: 0 after --help (printed to stdout), 2 after a usage error (printed to
// stderr with the reason and a pointer to --help).
inline int parseCommandLine(CLI::App& app, int argc, char** argv) {
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i)
    if (i == 0 || std::string(argv[i]).find(":=") == std::string::npos) args.push_back(argv[i]);
  try {
    app.parse(static_cast<int>(args.size()), args.data());
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  return -1;
}

}  // namespace rcbc::tools
