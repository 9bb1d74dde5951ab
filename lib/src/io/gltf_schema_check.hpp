#pragma once
// Type checks on the glTF JSON fields sortboth uses. tinygltf falls back to defaults
// when a field has the wrong type (e.g. pbrMetallicRoughness as an array gives a white
// material), which would be a silently wrong scene; this makes it a LoadError.
#include <filesystem>

namespace sb::detail {

/// Throws sb::LoadError when a used field of the file's JSON has the wrong type.
void checkGltfSchema(const std::filesystem::path& path);

}  // namespace sb::detail
