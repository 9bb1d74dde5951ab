// The header in front of every MPI transport message: magic, protocol version, message
// kind (the tag), frame id and payload size. Its own file so the decode is fuzzed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

namespace sb::detail {

inline constexpr size_t kMessageHeaderBytes = 24;

void writeMessageHeader(std::span<uint8_t, kMessageHeaderBytes> out, int kind, uint32_t frame, uint64_t payloadBytes);

// What is wrong with `message` (header plus payload) for a receiver that expects `kind`
// in frame `frame` (0: any frame), e.g. "a message with a bad magic number"; nothing
// when it is sound and its payload is the rest of `message`.
std::optional<std::string> messageHeaderProblem(std::span<const uint8_t> message, int kind, uint32_t frame);

}  // namespace sb::detail
