#pragma once
// Reading glTF accessors as people ship them: any component type (normalized or not, as
// KHR_mesh_quantization allows), byte strides, sparse substitutions, and buffer views
// compressed with EXT_meshopt_compression (decoded once, up front). Every offset, count
// and index is checked; a problem is an sb::LoadError naming the file.
#include <tiny_gltf.h>

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace sb::detail {

class GltfBuffers {
 public:
  /// Decodes every EXT_meshopt_compression buffer view of the model, one per core at a time.
  GltfBuffers(std::string file, const tinygltf::Model& model);

  /// Accessor a as count x components floats: float data as is, integers converted (and
  /// divided to [0, 1] or [-1, 1] when normalized). allowed lists the accepted component
  /// types; components the accepted shapes' component counts (e.g. {3, 4}).
  /// alwaysNormalized: integers are normalized whatever the accessor says (colours, weights).
  std::vector<float> floats(int a, const std::string& what, const std::vector<int>& allowed, const std::vector<int>& components,
                            bool alwaysNormalized = false) const;
  /// Accessor a as unsigned integers (indices, joints), SCALAR or VECn.
  std::vector<uint32_t> integers(int a, const std::string& what, const std::vector<int>& allowed) const;
  /// Components per element of accessor a (after the checks of floats/integers).
  int componentsOf(int a) const;
  /// The bytes of buffer view v (decoded when compressed), checked against its buffer.
  std::pair<const uint8_t*, size_t> bufferView(int v, const std::string& what) const;

 private:
  struct Raw {
    std::vector<uint8_t> bytes;  // count x element, tightly packed, sparse values applied
    int componentType = 0, components = 0;
    bool normalized = false;
    size_t count = 0;
  };
  Raw raw(int a, const std::string& what) const;
  std::vector<uint8_t> decodeMeshopt(int view, const tinygltf::Value& ext) const;
  [[noreturn]] void fail(const std::string& problem) const;

  std::string file_;
  const tinygltf::Model& model_;
  std::map<int, std::vector<uint8_t>> decoded_;  // EXT_meshopt_compression views
};

/// Runs work(0 .. count-1) on up to one thread per core; rethrows the first exception.
void forEachInParallel(size_t count, const std::function<void(size_t)>& work);

/// Bytes of one component of a glTF component type (0 when unknown).
size_t gltfComponentSize(int componentType);
/// Components of a glTF accessor type (SCALAR 1 ... MAT4 16; 0 when unknown).
int gltfComponentCount(int type);

}  // namespace sb::detail
