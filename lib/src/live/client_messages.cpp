// parseClientMessage: nlohmann::json without exceptions for the syntax, then every field
// checked by hand.
#include "live/client_messages.hpp"

#include <cmath>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>

#include "sortboth/error.hpp"

namespace sb::detail {
namespace {

using nlohmann::json;

[[noreturn]] void refuse(const std::string& why) { throw Error(ErrorCode::InvalidArgument, "bad message: " + why); }

void onlyFields(const json& j, std::initializer_list<const char*> allowed) {
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    for (const char* a : allowed) known = known || key == a;
    if (!known) refuse("unknown field \"" + key.substr(0, 40) + "\"");
  }
}

// The range of each view value; the parser and checkViewInRange share them.
struct Range {
  const char* field;
  double lo, hi;
};
constexpr Range kAzimuth{"azimuth", -1e6, 1e6}, kElevation{"elevation", -90, 90}, kDistance{"distance", 0.01, 1000},
    kPanRight{"pan_right", -1000, 1000}, kPanUp{"pan_up", -1000, 1000};

float inRange(const Range& r, double v) {
  if (!std::isfinite(v) || v < r.lo || v > r.hi)
    refuse(std::string("\"") + r.field + "\" is out of range or not finite");
  return static_cast<float>(v);
}

// A finite number within its range.
float number(const json& j, const Range& r) {
  const auto it = j.find(r.field);
  if (it == j.end()) refuse(std::string("no \"") + r.field + "\"");
  if (!it->is_number()) refuse(std::string("\"") + r.field + "\" is not a number");
  return inRange(r, it->get<double>());
}

uint64_t counter(const json& j, const char* field) {
  const auto it = j.find(field);
  if (it == j.end() || !it->is_number_unsigned())
    refuse(std::string("\"") + field + "\" is not a non-negative integer");
  return it->get<uint64_t>();
}

bool flag(const json& j, const char* field) {
  const auto it = j.find(field);
  if (it == j.end() || !it->is_boolean()) refuse(std::string("\"") + field + "\" is not true or false");
  return it->get<bool>();
}

}  // namespace

void checkViewInRange(const OrbitView& v) {
  inRange(kAzimuth, v.azimuthDeg);
  inRange(kElevation, v.elevationDeg);
  inRange(kDistance, v.distanceScale);
  inRange(kPanRight, v.panRight);
  inRange(kPanUp, v.panUp);
}

std::string sizeText(const FrameSizeChoice& size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

ClientMessage parseClientMessage(std::string_view text, std::span<const FrameSizeChoice> sizes) {
  const json j = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) refuse("not JSON");
  if (!j.is_object()) refuse("not a JSON object");
  const auto type = j.find("type");
  if (type == j.end() || !type->is_string()) refuse("no \"type\"");
  const std::string& kind = type->get_ref<const std::string&>();
  if (kind == "view") {
    onlyFields(j, {"type", "input", "azimuth", "elevation", "distance", "pan_right", "pan_up"});
    ViewInput v;
    v.input = counter(j, "input");
    v.view.azimuthDeg = number(j, kAzimuth);
    v.view.elevationDeg = number(j, kElevation);
    v.view.distanceScale = number(j, kDistance);
    v.view.panRight = number(j, kPanRight);
    v.view.panUp = number(j, kPanUp);
    return v;
  }
  if (kind == "settings") {
    onlyFields(j, {"type", "overlay", "render_feedback", "sparse", "size"});
    SettingsInput s{
        .overlay = flag(j, "overlay"), .renderFeedback = flag(j, "render_feedback"), .sparse = flag(j, "sparse")};
    const auto size = j.find("size");
    if (size == j.end() || !size->is_string()) refuse("\"size\" is not a WxH string");
    for (const FrameSizeChoice& choice : sizes)
      if (sizeText(choice) == size->get_ref<const std::string&>()) s.size = choice;
    if (s.size.width == 0) refuse("\"size\" is not one of the sizes offered");
    return s;
  }
  if (kind == "ack") {
    onlyFields(j, {"type", "frame"});
    return AckInput{counter(j, "frame")};
  }
  if (kind == "save") {
    onlyFields(j, {"type"});
    return SaveInput{};
  }
  refuse("unknown type \"" + kind.substr(0, 40) + "\"");
}

}  // namespace sb::detail
