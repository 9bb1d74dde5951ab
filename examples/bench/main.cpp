// sortboth-bench: benchmarks that print tables (never timed tests). Quote medians and
// ratios from one run: these machines are shared and noisy.
#include <fmt/core.h>

#include "bench/benches.hpp"
#include "sortboth/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"sortboth benchmarks: each subcommand prints a table and can write JSON lines."};
  app.require_subcommand(1);
  int exitCode = 0;
  sb::bench::addRenderBench(app, exitCode);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const sb::Error& e) {
    fmt::print(stderr, "sortboth-bench: {}\n", e.what());
    return e.code() == sb::ErrorCode::InvalidArgument ? 2 : 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "sortboth-bench: {}\n", e.what());
    return 1;
  }
  return exitCode;
}
