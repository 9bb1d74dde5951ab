// The header that goes before every MPI transport message's payload, as an MPI message
// of its own: magic, protocol version, message kind (the tag), frame id and payload size.
// Its own file so the decode is fuzzed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

namespace sb::detail {

inline constexpr size_t kMessageHeaderBytes = 24;

void writeMessageHeader(std::span<uint8_t, kMessageHeaderBytes> out, int kind, uint32_t frame, uint64_t payloadBytes);

// What is wrong with `header` (kMessageHeaderBytes) for a receiver that expects `kind` in
// frame `frame` (0: any frame), e.g. "a message with a bad magic number"; nothing when it
// is sound, and then payloadBytes is the size of the payload it announces.
std::optional<std::string> messageHeaderProblem(std::span<const uint8_t> header, int kind, uint32_t frame,
                                                uint64_t& payloadBytes);

}  // namespace sb::detail
