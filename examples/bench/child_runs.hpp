#pragma once
// Benchmarks that need a fresh process per run (LP_NUM_THREADS is read when lavapipe
// starts; peak memory only grows) re-run this binary with --child and read one JSON
// object per output line.
#include <fmt/core.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sortboth/error.hpp"

namespace sb::bench {

/// 'text' quoted for /bin/sh.
inline std::string shellQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// This executable, for re-running it.
inline std::string selfPath() { return std::filesystem::read_symlink("/proc/self/exe").string(); }

/// Runs `environment self arguments` and returns the JSON lines it printed; throws when
/// the child fails. onLine sees each object as it arrives (progress).
template <typename OnLine>
std::vector<nlohmann::json> runChildProcess(const std::string& environment, const std::string& arguments,
                                            OnLine&& onLine) {
  const std::string command = environment + " " + shellQuote(selfPath()) + " " + arguments;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) throw Error(ErrorCode::Io, "cannot start " + selfPath());
  std::vector<nlohmann::json> lines;
  char buffer[1 << 16];
  while (std::fgets(buffer, sizeof buffer, pipe.get())) {
    lines.push_back(nlohmann::json::parse(buffer));
    onLine(lines.back());
  }
  if (const int status = pclose(pipe.release()); status != 0) {
    throw Error(ErrorCode::Vulkan, fmt::format("benchmark child '{}' failed (status {})", arguments, status));
  }
  return lines;
}

/// Median of a non-empty list.
double median(std::vector<double> values);

}  // namespace sb::bench
