#pragma once
// Parsing of the value formats the command-line tools share: WxH, X,Y,W,H, I/K,
// comma lists. Each throws sb::Error(InvalidArgument) with the offending text.
#include <cstdint>
#include <string>
#include <vector>

#include "sortboth/camera.hpp"
#include "sortboth/composite.hpp"
#include "sortboth/geometry.hpp"

namespace sb::cli {

struct FrameSize {
  uint32_t width;
  uint32_t height;
};

/// "1280x960" -> {1280, 960}; both must be positive.
FrameSize parseSize(const std::string& text);
/// "X,Y,W,H" -> Rect.
Rect parseRect(const std::string& text);
/// "I/K" -> {I, K}.
std::pair<uint32_t, uint32_t> parseSlabIndex(const std::string& text);
/// "a,b" -> two floats.
std::pair<float, float> parseFloatPair(const std::string& text);
/// "AZ,EL,DIST" -> OrbitView.
OrbitView parseView(const std::string& text);
/// "1,2,3" -> {1, 2, 3}.
std::vector<uint64_t> parseCountList(const std::string& text);

/// "over,depth" -> compositing modes (each "over" or "depth").
std::vector<CompositeMode> parseCompositeModes(const std::string& text);

/// "1,2,0.5": positive finite node capabilities.
std::vector<float> parseCapabilityList(const std::string& text);

/// A frame's file name from a pattern holding exactly one %d conversion (flags "0" and a
/// width of at most 2 digits allowed; "%%" is a literal %), e.g. out/frame_%04d.exr.
/// Throws sb::Error(InvalidArgument) for any other conversion (%s, %n, ...) or none.
std::string frameFileName(const std::string& pattern, uint32_t frame);

}  // namespace sb::cli
