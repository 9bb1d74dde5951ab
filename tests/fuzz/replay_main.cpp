// Replays files through a fuzz target's LLVMFuzzerTestOneInput without libFuzzer, so the
// kept regressions and seeds run in every ctest (unit label). A finding crashes or traps,
// as under the fuzzer; an sb::Error is a clean outcome.
//   fuzz_replay_<target> FILE_OR_FOLDER...
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

void replay(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
}

}  // namespace

int main(int argc, char** argv) {
  size_t inputs = 0;
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path root = argv[i];
    if (std::filesystem::is_regular_file(root)) {
      replay(root);
      ++inputs;
      continue;
    }
    if (!std::filesystem::is_directory(root)) {
      std::fprintf(stderr, "fuzz replay: no such file or folder: %s\n", argv[i]);
      return 1;
    }
    for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
      if (entry.is_regular_file()) {
        replay(entry.path());
        ++inputs;
      }
    }
  }
  if (inputs == 0) {
    std::fprintf(stderr, "fuzz replay: no inputs\n");
    return 1;
  }
  std::printf("fuzz replay: %zu inputs, each a clean outcome\n", inputs);
  return 0;
}
