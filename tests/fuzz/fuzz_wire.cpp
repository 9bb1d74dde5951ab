// libFuzzer target: every wire-format decode a peer's bytes reach: tile and slab
// assignments, the frame command, the node report, the MPI message header, active-pixel
// pieces and display tiles; the first byte picks which.
#include "pipeline/assignments.hpp"
#include "composite/layer_rows.hpp"
#include "fuzz/fuzz_input.hpp"
#include "pipeline/display_tiles.hpp"
#include "pipeline/frame_messages.hpp"
#include "sortboth/pipeline.hpp"
#include "transport/message_header.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::span<const uint8_t> bytes(data + 1, size - 1);
  return sb::fuzz::expectCleanOutcome([&] {
    switch (data[0] % 7) {
      case 0:
        sb::TileAssignment::decode(bytes);
        break;
      case 1:
        sb::SlabAssignment::decode(bytes);
        break;
      case 2:
        sb::detail::FrameCommand::decode(bytes);
        break;
      case 3:
        sb::detail::decodeNodeReport(bytes);
        break;
      case 4:
        for (const uint32_t frame : {0u, 1u, 7u}) {
          uint64_t payload = 0;
          if (!sb::detail::messageHeaderProblem(bytes, 20, frame, payload) &&
              bytes.size() != sb::detail::kMessageHeaderBytes)
            __builtin_trap();
        }
        break;
      case 6:
        for (const sb::DisplayCompression codec : {sb::DisplayCompression::None, sb::DisplayCompression::Lz4}) {
          sb::Image tile(13, 7);
          sb::detail::decodeDisplayTile(bytes, codec, tile);
        }
        break;
      default: {
        const std::vector<uint8_t> message(bytes.begin(), bytes.end());
        for (const sb::CompositeMode mode : {sb::CompositeMode::Over, sb::CompositeMode::Depth})
          sb::detail::decodeSparse(message, 13, 7, sb::PixelFormat::Rgba8, mode);
      }
    }
  });
}
