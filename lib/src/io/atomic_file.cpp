#include "io/atomic_file.hpp"

#include <unistd.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include <random>
#include <string>
#include <system_error>

#include "sortboth/error.hpp"
#include "sortboth/image_io.hpp"

namespace sb::detail {

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  std::random_device random;
  const std::string unique = std::to_string(::getpid()) + "-" + std::to_string(random());
  // Hidden, and with the real extension last so format detection by name still works.
  temporary_ =
      target_.parent_path() / ("." + target_.stem().string() + ".tmp-" + unique + target_.extension().string());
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
    throw Error(ErrorCode::Io,
                "cannot move " + temporary_.string() + " to " + target_.string() + ": " + error.message());
  }
  committed_ = true;
}

}  // namespace sb::detail

namespace sb {

size_t removeUnfinishedWrites(const std::vector<std::filesystem::path>& files) {
  // AtomicFile's temporaries: ".<stem>.tmp-<unique><extension>" in the target's folder.
  std::map<std::filesystem::path, std::set<std::string>> stemsByFolder;
  for (const std::filesystem::path& f : files) stemsByFolder[f.parent_path()].insert(f.stem().string());
  size_t removed = 0;
  for (const auto& [folder, stems] : stemsByFolder) {
    std::error_code error;
    for (const auto& entry : std::filesystem::directory_iterator(folder.empty() ? "." : folder, error)) {
      const std::string name = entry.path().filename().string();
      const size_t tmp = name.find(".tmp-");
      if (name.size() > 1 && name[0] == '.' && tmp != std::string::npos && stems.count(name.substr(1, tmp - 1))) {
        removed += std::filesystem::remove(entry.path(), error) ? 1 : 0;
      }
    }
  }
  return removed;
}

}  // namespace sb
