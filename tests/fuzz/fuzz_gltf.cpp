// libFuzzer target: the glTF loader (.glb when the input starts with the binary magic,
// else .gltf), Draco, meshopt, sparse, instancing and skins included; loaded whole, and
// as a distributed rank that holds every other group's run (the second, partial walk).
#include "fuzz/fuzz_input.hpp"
#include "sortboth/model_loading.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool binary = size >= 4 && std::string(reinterpret_cast<const char*>(data), 4) == "glTF";
  const auto path = sb::fuzz::inputFile(data, size, binary ? ".glb" : ".gltf");
  // A load that succeeds must give a sound scene.
  const auto loadAndCheck = [&](const sb::ModelOptions& options) {
    return sb::fuzz::expectCleanOutcome([&] {
      const sb::Scene scene = sb::loadModel(path, options);
      try {
        scene.validate();
      } catch (const sb::Error&) {
        __builtin_trap();
      }
    });
  };
  const int whole = loadAndCheck({});
  const int share = loadAndCheck({.hold = [](const sb::Scene& metadata) {
    const auto groups = uint32_t(metadata.groups.size());
    return sb::GroupRange{groups / 3, groups / 2 - groups / 3};
  }});
  return whole | share;
}
