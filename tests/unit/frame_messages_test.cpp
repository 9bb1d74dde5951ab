// The wire formats of one frame: what goes out comes back bit for bit, and every
// malformed message is an sb::Error(Transport), never undefined behaviour.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pipeline/assignments.hpp"
#include "pipeline/frame_messages.hpp"
#include "sortboth/builtin_scenes.hpp"
#include "sortboth/cluster_renderer.hpp"
#include "sortboth/error.hpp"
#include "transport/message_header.hpp"

namespace sb::detail {
namespace {

void expectTransportError(const std::function<void()>& fn, const std::string& words) {
  try {
    fn();
    ADD_FAILURE() << "no error for: " << words;
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Transport) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(FrameMessages, CommandsRoundTripBitForBit) {
  const Scene scene = makeBuiltinScene("molecule", {.triangles = 2000});
  FrameCommand c{.frame = 7,
                 .width = 97,
                 .height = 131,
                 .overlay = true,
                 .sparse = false,
                 .camera = Camera::orbit(scene.bounds, {200, -30, 1.3f}, 97.0f / 131.0f)};
  const FrameCommand back = FrameCommand::decode(c.encode());
  EXPECT_EQ(back.kind, FrameCommand::Kind::Render);
  EXPECT_EQ(back.frame, 7u);
  EXPECT_EQ(back.width, 97u);
  EXPECT_TRUE(back.overlay);
  EXPECT_FALSE(back.sparse);
  EXPECT_TRUE(back.renderFeedback);
  EXPECT_EQ(back.camera.view, c.camera.view);
  EXPECT_EQ(back.camera.projection, c.camera.projection);
  EXPECT_EQ(back.camera.farPlane, c.camera.farPlane);
  EXPECT_EQ(FrameCommand::decode(FrameCommand{.kind = FrameCommand::Kind::Close}.encode()).kind,
            FrameCommand::Kind::Close);
}

TEST(FrameMessages, MalformedCommandsAreTransportErrors) {
  FrameCommand c{.frame = 1, .width = 64, .height = 48};
  std::vector<uint8_t> bytes = c.encode();
  expectTransportError([&] { FrameCommand::decode({bytes.data(), bytes.size() - 1}); }, "frame command");
  std::vector<uint8_t> wrong = bytes;
  wrong[0] ^= 1;
  expectTransportError([&] { FrameCommand::decode(wrong); }, "bad magic");
  wrong = bytes;
  wrong[4] = 9;  // kind
  expectTransportError([&] { FrameCommand::decode(wrong); }, "kind");
  c.width = kMaxFrameSide + 1;
  expectTransportError([&] { FrameCommand::decode(c.encode()); }, "frame");
  c.width = 64;
  c.camera.view[1][2] = std::numeric_limits<float>::quiet_NaN();
  expectTransportError([&] { FrameCommand::decode(c.encode()); }, "not finite");
}

TEST(FrameMessages, NodeReportsRoundTripAndRejectNonsense) {
  const NodeFrameStats r{.renderMs = 12.5,
                         .compositeMs = 3.25,
                         .trianglesDrawn = 123456,
                         .bytesInCluster = 99,
                         .bytesHeadToNodes = 7,
                         .compositeDevice = ComputeDevice::Gpu};
  const NodeFrameStats back = decodeNodeReport(encodeNodeReport(r));
  EXPECT_EQ(back.renderMs, 12.5);
  EXPECT_EQ(back.trianglesDrawn, 123456u);
  EXPECT_EQ(back.compositeDevice, ComputeDevice::Gpu);
  std::vector<uint8_t> bytes = encodeNodeReport(r);
  expectTransportError([&] { decodeNodeReport({bytes.data(), 3}); }, "node report");
  NodeFrameStats negative = r;
  negative.renderMs = -1;
  expectTransportError([&] { decodeNodeReport(encodeNodeReport(negative)); }, "negative");
  bytes[4] = 7;  // device
  expectTransportError([&] { decodeNodeReport(bytes); }, "device");
}

TEST(FrameMessages, TilesAndGroupsAreCheckedAgainstTheFrameAndScene) {
  EXPECT_NO_THROW(checkTileInFrame({0, 0, 64, 48}, 64, 48, "tile"));
  expectTransportError([] { checkTileInFrame({1, 0, 64, 48}, 64, 48, "tile"); }, "not inside");
  expectTransportError([] { checkTileInFrame({0, 0, 0, 48}, 64, 48, "tile"); }, "not inside");
  expectTransportError([] { checkTileInFrame({4294967295u, 0, 2, 2}, 64, 48, "tile"); }, "not inside");
  EXPECT_NO_THROW(checkGroupIds({0, 3}, 4, "slab"));
  expectTransportError([] { checkGroupIds({0, 4}, 4, "slab"); }, "group 4");
  expectTransportError([] { TileAssignment::decode(std::vector<uint8_t>(7)); }, "malformed");
}

TEST(FrameMessages, MessageHeadersNameWhatIsWrong) {
  std::vector<uint8_t> header(kMessageHeaderBytes);
  writeMessageHeader(std::span<uint8_t, kMessageHeaderBytes>(header.data(), kMessageHeaderBytes), 20, 3, 5);
  uint64_t payload = 0;
  EXPECT_EQ(messageHeaderProblem(header, 20, 3, payload), std::nullopt);
  EXPECT_EQ(payload, 5u);
  EXPECT_EQ(messageHeaderProblem(header, 20, 0, payload), std::nullopt);  // 0: any frame
  EXPECT_EQ(messageHeaderProblem(header, 30, 3, payload).value_or(""), "a message of the wrong kind");
  EXPECT_EQ(messageHeaderProblem(header, 20, 4, payload).value_or(""), "a message of frame 3");
  EXPECT_EQ(messageHeaderProblem({header.data(), 23}, 20, 3, payload).value_or(""), "a header of 23 bytes");
  header.push_back(0);
  EXPECT_EQ(messageHeaderProblem(header, 20, 3, payload).value_or(""), "a header of 25 bytes");
  header.pop_back();
  header[4] = 9;  // version
  EXPECT_EQ(messageHeaderProblem(header, 20, 3, payload).value_or(""), "a message of protocol version 9");
  header[0] ^= 1;
  EXPECT_EQ(messageHeaderProblem(header, 20, 3, payload).value_or(""), "a message with a bad magic number");
}

}  // namespace
}  // namespace sb::detail
