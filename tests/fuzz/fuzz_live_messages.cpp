// libFuzzer target: what a browser may send the live viewer (parseClientMessage).
#include "fuzz/fuzz_input.hpp"
#include "live/client_messages.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::vector<sb::detail::FrameSizeChoice> sizes{{320, 240}, {1280, 960}};
  return sb::fuzz::expectCleanOutcome(
      [&] { sb::detail::parseClientMessage(std::string_view(reinterpret_cast<const char*>(data), size), sizes); });
}
