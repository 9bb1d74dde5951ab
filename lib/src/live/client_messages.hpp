#pragma once
// What a browser may send the live viewer, as JSON text: a view, settings, a frame
// acknowledgement or a save request. Parsing is strict, because clients are untrusted:
// an unknown type or field, a value of the wrong kind, out of range or not finite, is
// an sb::Error(InvalidArgument) that closes the connection.
#include <cstdint>
#include <span>
#include <string_view>
#include <variant>

#include "sortboth/camera.hpp"

namespace sb::detail {

struct FrameSizeChoice {
  uint32_t width = 0, height = 0;
  bool operator==(const FrameSizeChoice&) const = default;
};

/// {"type":"view","input":N,"azimuth","elevation","distance","pan_right","pan_up"}
struct ViewInput {
  uint64_t input = 0;  ///< the page's event number, echoed in the frame that shows it
  OrbitView view;
};
/// {"type":"settings","overlay","render_feedback","sparse" (booleans),"size":"WxH"}
struct SettingsInput {
  bool overlay = false, renderFeedback = true, sparse = true;
  FrameSizeChoice size;
  bool operator==(const SettingsInput&) const = default;
};
/// {"type":"ack","frame":N}: the page has shown frame N
struct AckInput {
  uint64_t frame = 0;
};
/// {"type":"save"}
struct SaveInput {};

using ClientMessage = std::variant<ViewInput, SettingsInput, AckInput, SaveInput>;

/// sizes: the frame sizes the page was offered; a settings message must pick one.
ClientMessage parseClientMessage(std::string_view text, std::span<const FrameSizeChoice> sizes);

/// What a view message's values must be, for a view from elsewhere (the start view):
/// throws sb::Error(InvalidArgument) naming the first value out of range or not finite.
void checkViewInRange(const OrbitView& view);

/// "WxH" of a size.
std::string sizeText(const FrameSizeChoice& size);

}  // namespace sb::detail
