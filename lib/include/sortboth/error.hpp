#pragma once
// Typed errors: every expected failure (bad argument, Vulkan failure, I/O, bad input
// file) is an sb::Error with a code callers can branch on and a message for people.
#include <stdexcept>
#include <string>

namespace sb {

/// What kind of failure an sb::Error reports.
enum class ErrorCode {
  InvalidArgument,  ///< a caller passed a value outside the documented range
  Vulkan,           ///< a Vulkan call failed, or no usable device exists
  Io,               ///< reading or writing a file failed
  Load,             ///< an input file is malformed
  Validation,       ///< the Vulkan validation layer reported a problem
  Transport,        ///< a message could not be sent or received, was malformed, or a peer rank failed
  Internal,         ///< a broken invariant inside sortboth: a bug, not bad input
  OutOfMemory,      ///< an allocation failed; the message says what was being done
};

/// Returns a short lower-case name of the code ("invalid argument", "vulkan", ...).
const char* errorCodeName(ErrorCode code) noexcept;

/// The exception type of the library; what() is a complete sentence for a user.
class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  /// The kind of failure.
  ErrorCode code() const noexcept { return code_; }

 private:
  ErrorCode code_;
};

/// A malformed or unreadable input file; what() names the file and the problem.
class LoadError : public Error {
 public:
  LoadError(const std::string& file, const std::string& problem)
      : Error(ErrorCode::Load, file + ": " + problem), file_(file) {}
  /// The file that failed to load.
  const std::string& file() const noexcept { return file_; }

 private:
  std::string file_;
};

inline const char* errorCodeName(ErrorCode code) noexcept {
  switch (code) {
    case ErrorCode::InvalidArgument:
      return "invalid argument";
    case ErrorCode::Vulkan:
      return "vulkan";
    case ErrorCode::Io:
      return "i/o";
    case ErrorCode::Load:
      return "load";
    case ErrorCode::Validation:
      return "validation";
    case ErrorCode::Transport:
      return "transport";
    case ErrorCode::Internal:
      return "internal";
    case ErrorCode::OutOfMemory:
      return "out of memory";
  }
  return "unknown";
}

}  // namespace sb
