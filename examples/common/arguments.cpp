#include "common/arguments.hpp"

#include <cctype>
#include <charconv>
#include <sstream>

#include "sortboth/cluster_renderer.hpp"
#include "sortboth/error.hpp"
#include "sortboth/memory_budget.hpp"

namespace sb::cli {
namespace {

[[noreturn]] void fail(const std::string& what, const std::string& text) {
  throw Error(ErrorCode::InvalidArgument, "invalid " + what + " '" + text + "'");
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::stringstream stream(text);
  std::string part;
  while (std::getline(stream, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.emplace_back();
  return parts;
}

uint64_t parseUnsigned(const std::string& part, const std::string& what, const std::string& text) {
  uint64_t value = 0;
  const auto [end, error] = std::from_chars(part.data(), part.data() + part.size(), value);
  if (part.empty() || error != std::errc{} || end != part.data() + part.size()) fail(what, text);
  return value;
}

uint32_t parseU32(const std::string& part, const std::string& what, const std::string& text) {
  const uint64_t value = parseUnsigned(part, what, text);
  if (value > UINT32_MAX) fail(what, text);
  return static_cast<uint32_t>(value);
}

float parseFloat(const std::string& part, const std::string& what, const std::string& text) {
  try {
    size_t used = 0;
    const float value = std::stof(part, &used);
    if (used != part.size() || !std::isfinite(value)) fail(what, text);
    return value;
  } catch (const std::logic_error&) {
    fail(what, text);
  }
}

}  // namespace

FrameSize parseSize(const std::string& text) {
  const auto parts = split(text, 'x');
  if (parts.size() != 2) fail("size (expected WxH)", text);
  const FrameSize size{parseU32(parts[0], "size", text), parseU32(parts[1], "size", text)};
  if (size.width == 0 || size.height == 0) fail("size (width and height must be positive)", text);
  if (size.width > kMaxFrameSide || size.height > kMaxFrameSide) {
    throw Error(ErrorCode::InvalidArgument,
                "--size " + text + ": at most " + std::to_string(kMaxFrameSide) + " pixels on each side");
  }
  checkFrameFits(size.width, size.height);  // before any work: nothing allocated, nothing written
  return size;
}

Rect parseRect(const std::string& text) {
  const auto parts = split(text, ',');
  if (parts.size() != 4) fail("tile (expected X,Y,W,H)", text);
  return {parseU32(parts[0], "tile", text), parseU32(parts[1], "tile", text), parseU32(parts[2], "tile", text),
          parseU32(parts[3], "tile", text)};
}

std::pair<uint32_t, uint32_t> parseSlabIndex(const std::string& text) {
  const auto parts = split(text, '/');
  if (parts.size() != 2) fail("slab (expected I/K)", text);
  return {parseU32(parts[0], "slab", text), parseU32(parts[1], "slab", text)};
}

std::pair<float, float> parseFloatPair(const std::string& text) {
  const auto parts = split(text, ',');
  if (parts.size() != 2) fail("range (expected NEAR,FAR)", text);
  return {parseFloat(parts[0], "range", text), parseFloat(parts[1], "range", text)};
}

OrbitView parseView(const std::string& text) {
  const auto parts = split(text, ',');
  if (parts.size() != 3) fail("view (expected AZ,EL,DIST)", text);
  OrbitView view{parseFloat(parts[0], "view", text), parseFloat(parts[1], "view", text),
                 parseFloat(parts[2], "view", text)};
  if (view.distanceScale <= 0.0f) fail("view (DIST must be positive)", text);
  return view;
}

std::vector<uint64_t> parseCountList(const std::string& text) {
  std::vector<uint64_t> values;
  for (const std::string& part : split(text, ',')) {
    const uint64_t v = parseUnsigned(part, "list", text);
    if (v == 0) fail("list (values must be positive)", text);
    values.push_back(v);
  }
  if (values.empty()) fail("list", text);
  return values;
}

std::vector<CompositeMode> parseCompositeModes(const std::string& text) {
  std::vector<CompositeMode> modes;
  for (const std::string& part : split(text, ',')) {
    if (part != "over" && part != "depth") fail("mode list (each mode is over or depth)", text);
    modes.push_back(part == "depth" ? CompositeMode::Depth : CompositeMode::Over);
  }
  if (modes.empty()) fail("mode list", text);
  return modes;
}

std::vector<float> parseCapabilityList(const std::string& text) {
  std::vector<float> values;
  for (const std::string& part : split(text, ',')) {
    const float v = parseFloat(part, "weight list", text);
    if (!(v > 0.0f)) fail("weight list (values must be positive)", text);
    values.push_back(v);
  }
  if (values.empty()) fail("weight list", text);
  return values;
}

std::string frameFileName(const std::string& pattern, uint32_t frame) {
  auto bad = [&](const std::string& why) {
    return Error(ErrorCode::InvalidArgument,
                 "the output pattern '" + pattern + "' " + why + " (use one %d, e.g. out/frame_%04d.exr)");
  };
  std::string out;
  int conversions = 0;
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') {
      out += pattern[i];
      continue;
    }
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      out += '%';
      ++i;
      continue;
    }
    size_t j = i + 1;
    const bool zeros = j < pattern.size() && pattern[j] == '0';
    if (zeros) ++j;
    size_t width = 0, digits = 0;
    for (; j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])) && digits < 3; ++j, ++digits)
      width = width * 10 + size_t(pattern[j] - '0');
    if (digits > 2) throw bad("has a field width over 99");
    if (j >= pattern.size() || pattern[j] != 'd') throw bad("has a conversion other than %d");
    std::string number = std::to_string(frame);
    if (number.size() < width) number.insert(0, width - number.size(), zeros ? '0' : ' ');
    out += number;
    ++conversions;
    i = j;
  }
  if (conversions != 1) throw bad(conversions == 0 ? "has no frame number" : "has more than one frame number");
  return out;
}

}  // namespace sb::cli
