// bench: the exit-code contract of the benchmark programs, the CLI's: 0 on success, 2 for bad
// input or usage (one line on stderr naming the problem), 1 for an internal error.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "core/error.h"

namespace matchloc::bench {

// Parses the command line into `app`, then returns body()'s exit code.
template <typename Body>
int run_main(const char* program, CLI::App& app, int argc, char** argv, Body&& body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    return body();
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", program, e.what());
    return 1;
  }
}

}  // namespace matchloc::bench
