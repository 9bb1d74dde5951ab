#pragma once
// Type checks on the glTF JSON fields sortboth uses. tinygltf falls back to defaults
// when a field has the wrong type (e.g. pbrMetallicRoughness as an array gives a white
// material), which would be a silently wrong scene; this makes it a LoadError.
#include <filesystem>
#include <string>
#include <vector>

namespace sb::detail {

/// A glTF file read once, checked, and made loadable by tinygltf.
struct PreparedGltf {
  std::string bytes;  ///< the file, or a rewrite of it that tinygltf accepts (same content)
  bool binary = false;
  std::vector<std::string> warnings;  ///< required extensions that only change shading
};

/// Reads the file; throws sb::LoadError when a used field of its JSON has the wrong type
/// or it requires extensions sortboth does not support (all of them named).
PreparedGltf prepareGltf(const std::filesystem::path& path);

}  // namespace sb::detail
