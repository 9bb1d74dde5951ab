#pragma once
// What every fuzz target shares: the input written to a file of a given extension (the
// loaders read paths), and the rule that an sb::Error is an expected outcome while any
// other exception, crash, leak or hang is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "sortboth/error.hpp"

namespace sb::fuzz {

/// The input as a file named sortboth-fuzz-<pid><extension> in the temporary folder.
inline std::filesystem::path inputFile(const uint8_t* data, size_t size, const std::string& extension) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("sortboth-fuzz-" + std::to_string(getpid()) + extension);
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

/// Runs fn; an sb::Error is a clean refusal, anything else escapes to the fuzzer.
template <typename Fn>
int expectCleanOutcome(Fn fn) {
  try {
    fn();
  } catch (const Error&) {}
  return 0;
}

}  // namespace sb::fuzz
