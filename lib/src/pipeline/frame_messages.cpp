// Wire formats of the frame command and the node report: fixed-size little-endian
// records, floats bit for bit, so every rank sees the camera rank 0 chose.
#include "pipeline/frame_messages.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <string>

#include "sortboth/cluster_renderer.hpp"
#include "sortboth/error.hpp"

namespace sb::detail {
namespace {

constexpr uint32_t kCommandMagic = 0x46524D43;  // "FRMC"
constexpr uint32_t kReportMagic = 0x4E525054;   // "NRPT"

// Appends and reads fixed-size values in order.
struct Writer {
  std::vector<uint8_t> bytes;
  template <typename T>
  void put(const T& value) {
    const auto* p = reinterpret_cast<const uint8_t*>(&value);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
};

struct Reader {
  std::span<const uint8_t> bytes;
  size_t at = 0;
  template <typename T>
  T get() {
    T value;
    std::memcpy(&value, bytes.data() + at, sizeof(T));
    at += sizeof(T);
    return value;
  }
};

[[noreturn]] void malformed(const std::string& what) { throw Error(ErrorCode::Transport, "malformed " + what); }

constexpr size_t kCommandBytes = 6 * 4 + 34 * 4;
constexpr size_t kReportBytes = 4 + 4 + 3 * 8 + 3 * 8 + 3 * 8;

}  // namespace

bool isFinite(const Camera& camera) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(camera.view[c][r]) || !std::isfinite(camera.projection[c][r])) return false;
  return std::isfinite(camera.nearPlane) && std::isfinite(camera.farPlane);
}

std::vector<uint8_t> FrameCommand::encode() const {
  Writer w;
  for (const uint32_t word : {kCommandMagic, static_cast<uint32_t>(kind), frame, width, height}) w.put(word);
  w.put(uint32_t{overlay} | uint32_t{sparse} << 1 | uint32_t{renderFeedback} << 2);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) w.put(camera.view[c][r]);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) w.put(camera.projection[c][r]);
  w.put(camera.nearPlane);
  w.put(camera.farPlane);
  return std::move(w.bytes);
}

FrameCommand FrameCommand::decode(std::span<const uint8_t> bytes) {
  if (bytes.size() != kCommandBytes) malformed("frame command (" + std::to_string(bytes.size()) + " bytes)");
  Reader r{bytes};
  if (r.get<uint32_t>() != kCommandMagic) malformed("frame command (bad magic)");
  FrameCommand c;
  const auto kind = r.get<uint32_t>();
  if (kind != uint32_t(Kind::Render) && kind != uint32_t(Kind::Close))
    malformed("frame command (kind " + std::to_string(kind) + ")");
  c.kind = static_cast<Kind>(kind);
  c.frame = r.get<uint32_t>();
  c.width = r.get<uint32_t>();
  c.height = r.get<uint32_t>();
  const auto flags = r.get<uint32_t>();
  if (flags > 7) malformed("frame command (flags)");
  c.overlay = (flags & 1) != 0;
  c.sparse = (flags & 2) != 0;
  c.renderFeedback = (flags & 4) != 0;
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 4; ++row) c.camera.view[col][row] = r.get<float>();
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 4; ++row) c.camera.projection[col][row] = r.get<float>();
  c.camera.nearPlane = r.get<float>();
  c.camera.farPlane = r.get<float>();
  if (c.kind == Kind::Render) {
    if (c.width == 0 || c.height == 0 || c.width > kMaxFrameSide || c.height > kMaxFrameSide) {
      malformed("frame command (frame " + std::to_string(c.width) + "x" + std::to_string(c.height) + ")");
    }
    if (!isFinite(c.camera)) malformed("frame command (a camera value is not finite)");
  }
  return c;
}

std::vector<uint8_t> encodeNodeReport(const NodeFrameStats& report) {
  Writer w;
  w.put(kReportMagic);
  w.put(static_cast<uint32_t>(report.compositeDevice));
  w.put(report.renderMs);
  w.put(report.compositeMs);
  w.put(report.tileEncodeMs);
  w.put(report.trianglesDrawn);
  w.put(report.bytesInCluster);
  w.put(report.bytesHeadToNodes);
  w.put(report.sceneBytes);
  w.put(report.sceneBufferBytes);
  w.put(report.peakRssBytes);
  return std::move(w.bytes);
}

NodeFrameStats decodeNodeReport(std::span<const uint8_t> bytes) {
  if (bytes.size() != kReportBytes) malformed("node report (" + std::to_string(bytes.size()) + " bytes)");
  Reader r{bytes};
  if (r.get<uint32_t>() != kReportMagic) malformed("node report (bad magic)");
  NodeFrameStats s;
  const auto device = r.get<uint32_t>();
  if (device > uint32_t(ComputeDevice::Gpu)) malformed("node report (device " + std::to_string(device) + ")");
  s.compositeDevice = static_cast<ComputeDevice>(device);
  s.renderMs = r.get<double>();
  s.compositeMs = r.get<double>();
  s.tileEncodeMs = r.get<double>();
  if (!(s.renderMs >= 0) || !(s.compositeMs >= 0) || !(s.tileEncodeMs >= 0) || !std::isfinite(s.renderMs) ||
      !std::isfinite(s.compositeMs) || !std::isfinite(s.tileEncodeMs)) {
    malformed("node report (a time is negative or not finite)");
  }
  s.trianglesDrawn = r.get<uint64_t>();
  s.bytesInCluster = r.get<uint64_t>();
  s.bytesHeadToNodes = r.get<uint64_t>();
  s.sceneBytes = r.get<uint64_t>();
  s.sceneBufferBytes = r.get<uint64_t>();
  s.peakRssBytes = r.get<uint64_t>();
  return s;
}

void checkTileInFrame(const Rect& tile, uint32_t width, uint32_t height, const char* what) {
  if (tile.width == 0 || tile.height == 0 || uint64_t{tile.x} + tile.width > width ||
      uint64_t{tile.y} + tile.height > height) {
    throw Error(ErrorCode::Transport, std::string(what) + ": the tile " + std::to_string(tile.width) + "x" +
                                          std::to_string(tile.height) + "+" + std::to_string(tile.x) + "+" +
                                          std::to_string(tile.y) + " is not inside the " + std::to_string(width) + "x" +
                                          std::to_string(height) + " frame");
  }
}

void checkGroupIds(const std::vector<uint32_t>& groups, size_t groupCount, const char* what) {
  for (uint32_t g : groups)
    if (g >= groupCount) {
      throw Error(ErrorCode::Transport, std::string(what) + ": group " + std::to_string(g) +
                                            " does not exist (the scene has " + std::to_string(groupCount) + ")");
    }
}

}  // namespace sb::detail
