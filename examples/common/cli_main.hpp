#pragma once
// The one way every sortboth tool turns parse results and errors into exit codes:
// 0 success, 1 failure, 2 bad arguments; messages go to stderr prefixed by the tool,
// and a broken invariant (ErrorCode::Internal) says that it is a bug.
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <functional>
#include <new>
#include <string>
#include <vector>

#include "sortboth/error.hpp"

namespace sb::cli {

/// Refuses, with one sb::Error(InvalidArgument) naming them all ("--a, --b: why"), the
/// options of `names` given on app (options left at their defaults do not count). For
/// options a tool accepts in general but cannot honour in the mode asked for.
inline void refuseGiven(const CLI::App& app, const std::vector<std::string>& names, const std::string& why) {
  std::string given;
  for (const std::string& name : names)
    if (app.count(name) > 0) given += (given.empty() ? "" : ", ") + name;
  if (!given.empty()) throw Error(ErrorCode::InvalidArgument, given + ": " + why);
}

/// Parses argv into app, then runs body (which may also be empty when the work happens
/// in subcommand callbacks). Never throws. onUnexpected, when set, runs after the message
/// for failures other than bad arguments and bad input (the viewer ends the MPI job there,
/// since peers may be waiting for this rank).
inline int runTool(const char* tool, CLI::App& app, int argc, char** argv, const std::function<int()>& body,
                   const std::function<void()>& onUnexpected = {}) {
  try {
    app.parse(argc, argv);
    return body ? body() : 0;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const Error& e) {
    fmt::print(stderr, "{}: {}{}\n", tool, e.what(),
               e.code() == ErrorCode::Internal ? " (this is a bug in sortboth: please report it)" : "");
    if (onUnexpected && e.code() != ErrorCode::InvalidArgument && e.code() != ErrorCode::Load) onUnexpected();
    return e.code() == ErrorCode::InvalidArgument ? 2 : 1;
  } catch (const std::bad_alloc&) {  // the up-front estimates missed it: still say what to change
    fmt::print(stderr, "{}: ran out of memory (std::bad_alloc); a smaller --size, --triangles or --detail needs less\n",
               tool);
    if (onUnexpected) onUnexpected();
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "{}: {}\n", tool, e.what());
    if (onUnexpected) onUnexpected();
    return 1;
  }
}

}  // namespace sb::cli
