// libFuzzer target: the molecule loader through gemmi: PDB, mmCIF (a "data_" start) and
// either one gzip-compressed (the gzip magic), at the coarsest sphere detail.
#include "fuzz/fuzz_input.hpp"
#include "sortboth/model_loading.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string head(reinterpret_cast<const char*>(data), std::min<size_t>(size, 5));
  const bool gzip = size >= 2 && data[0] == 0x1f && data[1] == 0x8b;
  const std::string extension = head.rfind("data_", 0) == 0 ? ".cif" : ".pdb";
  const auto path = sb::fuzz::inputFile(data, size, gzip ? ".pdb.gz" : extension);
  return sb::fuzz::expectCleanOutcome([&] { sb::loadModel(path, {.molecule = {.detail = 0}}); });
}
