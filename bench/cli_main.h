#pragma once

// What both executables' main does with the parsed command line: run the
// chosen command and map its errors to exit statuses (2: bad input, 3: an
// internal error; otherwise `status`, which compare sets to 1 when
// --fail-if-worse trips).

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "core/error.h"

namespace gtrs::bench {

inline int RunCommandLine(CLI::App& app, int argc, char** argv, const int& status) {
  try {
    app.parse(argc, argv);  // runs the chosen command
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const core::InputError& e) {
    std::cerr << "gtrs-bench: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "gtrs-bench: internal error: " << e.what() << "\n";
    return 3;
  }
  return status;
}

}  // namespace gtrs::bench
