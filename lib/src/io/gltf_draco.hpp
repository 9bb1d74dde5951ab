#pragma once
// KHR_draco_mesh_compression: a primitive's geometry decoded with Debian's libdraco.
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace sb::detail {

/// One decoded Draco primitive: each requested attribute as count x components floats,
/// and the triangle list.
struct DracoPrimitive {
  size_t points = 0;
  std::map<std::string, std::vector<float>> attributes;  ///< by glTF name (POSITION, NORMAL, ...)
  std::map<std::string, int> components;
  std::vector<uint32_t> indices;
};

/// Decodes a Draco mesh; attributes maps glTF attribute names to Draco unique ids.
/// Throws sb::LoadError(file, "mesh M: ...") for a malformed stream or a missing id.
DracoPrimitive decodeDracoPrimitive(const std::string& file, const std::string& what, std::span<const uint8_t> bytes,
                                    const std::map<std::string, int>& attributes);

}  // namespace sb::detail
