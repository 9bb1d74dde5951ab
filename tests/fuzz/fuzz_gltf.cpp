// libFuzzer target: the glTF loader (.glb when the input starts with the binary magic,
// else .gltf), Draco, meshopt, sparse, instancing and skins included.
#include "fuzz/fuzz_input.hpp"
#include "sortboth/model_loading.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool binary = size >= 4 && std::string(reinterpret_cast<const char*>(data), 4) == "glTF";
  const auto path = sb::fuzz::inputFile(data, size, binary ? ".glb" : ".gltf");
  return sb::fuzz::expectCleanOutcome([&] { sb::loadModel(path); });
}
