#include "transport/message_header.hpp"

#include <cstring>

namespace sb::detail {
namespace {

constexpr uint32_t kMagic = 0x53425448;  // "SBTH"
constexpr uint16_t kVersion = 2;         // 2: the payload is a message of its own

struct Header {
  uint32_t magic;
  uint16_t version;
  uint16_t kind;
  uint32_t frame;
  uint32_t reserved;
  uint64_t size;
};
static_assert(sizeof(Header) == kMessageHeaderBytes);

}  // namespace

void writeMessageHeader(std::span<uint8_t, kMessageHeaderBytes> out, int kind, uint32_t frame, uint64_t payloadBytes) {
  const Header h{kMagic, kVersion, static_cast<uint16_t>(kind), frame, 0, payloadBytes};
  std::memcpy(out.data(), &h, sizeof h);
}

std::optional<std::string> messageHeaderProblem(std::span<const uint8_t> header, int kind, uint32_t frame,
                                                uint64_t& payloadBytes) {
  if (header.size() != sizeof(Header)) return "a header of " + std::to_string(header.size()) + " bytes";
  Header h;
  std::memcpy(&h, header.data(), sizeof h);
  if (h.magic != kMagic) return "a message with a bad magic number";
  if (h.version != kVersion) return "a message of protocol version " + std::to_string(h.version);
  if (h.kind != static_cast<uint16_t>(kind)) return "a message of the wrong kind";
  if (frame != 0 && h.frame != 0 && h.frame != frame) return "a message of frame " + std::to_string(h.frame);
  payloadBytes = h.size;
  return std::nullopt;
}

}  // namespace sb::detail
