#pragma once
// Reading glTF accessors as people ship them: any component type (normalized or not, as
// KHR_mesh_quantization allows), byte strides, sparse substitutions, and buffer views
// compressed with EXT_meshopt_compression (decoded once, up front). Every offset, count
// and index is checked; a problem is an sb::LoadError naming the file.
#include <tiny_gltf.h>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace sb::detail {

/// glTF component types, short (the loader's allowed-type lists).
constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT, kByte = TINYGLTF_COMPONENT_TYPE_BYTE,
              kUByte = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, kShort = TINYGLTF_COMPONENT_TYPE_SHORT,
              kUShort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, kUInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;

/// Random access to one accessor's elements, read in place from its buffer view (a
/// sparse or view-less accessor is materialised first), converted as GltfBuffers::floats
/// and integers do: a loader can stream a large primitive without decoding it whole.
class AccessorReader {
 public:
  AccessorReader() = default;
  /// Over floats held elsewhere (a decoded Draco attribute), components per element.
  static AccessorReader overFloats(const std::vector<float>& values, int components);
  /// Over unsigned integers held elsewhere (decoded Draco indices), one per element.
  static AccessorReader overIntegers(const std::vector<uint32_t>& values);

  size_t count() const { return count_; }
  int components() const { return components_; }
  /// Component c of element i as a float (integers converted, normalized if flagged).
  float component(size_t i, int c) const;
  /// Component c of element i as an unsigned integer (floats truncated).
  uint32_t integer(size_t i, int c = 0) const;

 private:
  friend class GltfBuffers;
  const uint8_t* data_ = nullptr;
  size_t stride_ = 0, componentSize_ = 0, count_ = 0;
  int componentType_ = 0, components_ = 0;
  bool normalized_ = false;
  std::shared_ptr<const std::vector<uint8_t>> owned_;  // sparse or view-less: the elements, packed (copies share them)
};

class GltfBuffers {
 public:
  /// Decodes every EXT_meshopt_compression buffer view of the model, one per core at a time.
  GltfBuffers(std::string file, const tinygltf::Model& model);

  /// Accessor a as count x components floats: float data as is, integers converted (and
  /// divided to [0, 1] or [-1, 1] when normalized). allowed lists the accepted component
  /// types; components the accepted shapes' component counts (e.g. {3, 4}).
  /// alwaysNormalized: integers are normalized whatever the accessor says (colours, weights).
  std::vector<float> floats(int a, const std::string& what, const std::vector<int>& allowed,
                            const std::vector<int>& components, bool alwaysNormalized = false) const;
  /// Accessor a as unsigned integers (indices, joints), SCALAR or VECn.
  std::vector<uint32_t> integers(int a, const std::string& what, const std::vector<int>& allowed) const;
  /// Accessor a for reading element by element, with the checks of floats.
  AccessorReader floatReader(int a, const std::string& what, const std::vector<int>& allowed,
                             const std::vector<int>& components, bool alwaysNormalized = false) const;
  /// Accessor a for reading element by element, with the checks of integers.
  AccessorReader integerReader(int a, const std::string& what, const std::vector<int>& allowed) const;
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
  AccessorReader reader(int a, const std::string& what, const std::vector<int>& allowed) const;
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
