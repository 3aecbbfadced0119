#pragma once
// The command lines' shared convention: parse, run, and turn what is thrown into one line on
// standard error ("NAME: error: ...") and an exit code: 0 done, 2 bad input or refused (a
// command-line error, a pgm::Error, an input that asks for more memory than there is), 1 an
// internal error.

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <new>
#include <string>

#include "pgm/error.hpp"
#include "pgm/io/atomic_file.hpp"

namespace cli_main {

// Runs write(stream) on standard output for an empty path or "-", else into the file, written
// to a temporary file and renamed (a failure leaves an earlier file as it was).
template <class Write>
void write_output(const std::string& path, Write&& write) {
  if (path.empty() || path == "-")
    write(std::cout);
  else
    pgm::write_file_atomically(path, write);
}

template <class Run>
int parse_and_run(CLI::App& app, const std::string& name, int argc, char** argv, Run&& run) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    return run();
  } catch (const pgm::Error& e) {
    std::cerr << name << ": error: " << e.what() << '\n';
    return 2;
  } catch (const std::bad_alloc&) {
    std::cerr << name << ": error: out of memory (an input asks for more than this machine has)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << name << ": internal error: " << e.what() << '\n';
    return 1;
  }
}

}  // namespace cli_main
