#pragma once
// A fresh, empty folder per test (named after it), removed afterwards.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace sb::test {

class TempFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::temp_directory_path() /
              ("sortboth-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::remove_all(folder_);
    std::filesystem::create_directories(folder_);
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }
  /// How many entries the folder holds (outputs only: temporaries must be gone).
  size_t fileCount() const {
    return static_cast<size_t>(
        std::distance(std::filesystem::directory_iterator(folder_), std::filesystem::directory_iterator()));
  }
  std::string out(const char* name) const { return (folder_ / name).string(); }

  std::filesystem::path folder_;
};

}  // namespace sb::test
