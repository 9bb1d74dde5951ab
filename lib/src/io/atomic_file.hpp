#pragma once
// A temporary path beside a target file, renamed onto it on commit and removed otherwise:
// readers see either the old file or the complete new one, never a partial write.
#include <filesystem>

namespace sb::detail {

class AtomicFile {
 public:
  /// Picks a unique temporary name in target's folder, keeping its extension.
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Where to write.
  const std::filesystem::path& temporaryPath() const { return temporary_; }
  /// Renames the temporary file onto the target; throws sb::Error(Io).
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  bool committed_ = false;
};

}  // namespace sb::detail
