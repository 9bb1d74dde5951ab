#include "io/atomic_file.hpp"

#include <unistd.h>

#include <random>
#include <string>
#include <system_error>

#include "sortboth/error.hpp"

namespace sb::detail {

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  std::random_device random;
  const std::string unique = std::to_string(::getpid()) + "-" + std::to_string(random());
  // Hidden, and with the real extension last so format detection by name still works.
  temporary_ = target_.parent_path() / ("." + target_.stem().string() + ".tmp-" + unique + target_.extension().string());
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ignored;
    std::filesystem::remove(temporary_, ignored);
  }
}

void AtomicFile::commit() {
  std::error_code error;
  std::filesystem::rename(temporary_, target_, error);
  if (error) {
    throw Error(ErrorCode::Io, "cannot move " + temporary_.string() + " to " + target_.string() + ": " + error.message());
  }
  committed_ = true;
}

}  // namespace sb::detail
