// The strict parse of what browsers send the live viewer.
#include "live/client_messages.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "sortboth/error.hpp"

namespace sb::detail {
namespace {

const std::vector<FrameSizeChoice> kSizes{{320, 240}, {1280, 960}};

std::string refusal(const std::string& text) {
  try {
    parseClientMessage(text, kSizes);
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    return e.what();
  }
  return "accepted";
}

TEST(LiveClientMessages, ViewsSettingsAcksAndSavesParse) {
  const ClientMessage v = parseClientMessage(
      R"({"type":"view","input":7,"azimuth":-400.5,"elevation":12,"distance":0.5,"pan_right":0.25,"pan_up":-1})",
      kSizes);
  const auto& view = std::get<ViewInput>(v);
  EXPECT_EQ(view.input, 7u);
  EXPECT_EQ(view.view.azimuthDeg, -400.5f);
  EXPECT_EQ(view.view.elevationDeg, 12.0f);
  EXPECT_EQ(view.view.distanceScale, 0.5f);
  EXPECT_EQ(view.view.panRight, 0.25f);
  EXPECT_EQ(view.view.panUp, -1.0f);
  const auto s = std::get<SettingsInput>(parseClientMessage(
      R"({"type":"settings","overlay":true,"render_feedback":false,"sparse":true,"size":"1280x960"})", kSizes));
  EXPECT_TRUE(s.overlay);
  EXPECT_FALSE(s.renderFeedback);
  EXPECT_EQ(s.size.width, 1280u);
  EXPECT_EQ(std::get<AckInput>(parseClientMessage(R"({"type":"ack","frame":3})", kSizes)).frame, 3u);
  EXPECT_TRUE(std::holds_alternative<SaveInput>(parseClientMessage(R"({"type":"save"})", kSizes)));
}

TEST(LiveClientMessages, HostileMessagesAreRefusedWithTheReason) {
  const std::string view = R"("input":1,"azimuth":0,"elevation":0,"distance":1,"pan_right":0,"pan_up":0)";
  EXPECT_NE(refusal("hello").find("not JSON"), std::string::npos);
  EXPECT_NE(refusal("").find("not JSON"), std::string::npos);
  EXPECT_NE(refusal("[1,2]").find("not a JSON object"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","input":1,"azimuth":NaN,"elevation":0,"distance":1,"pan_right":0,"pan_up":0})")
                .find("not JSON"),
            std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","input":1,"azimuth":1e999,"elevation":0,"distance":1,"pan_right":0,"pan_up":0})"),
            "accepted");
  EXPECT_NE(refusal(R"({"type":"view","input":1,"azimuth":1e300,"elevation":0,"distance":1,"pan_right":0,"pan_up":0})")
                .find("azimuth"),
            std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","input":1,"azimuth":0,"elevation":0,"distance":0,"pan_right":0,"pan_up":0})")
                .find("distance"),
            std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view",)" + view + R"(,"path":"/etc/passwd"})").find("unknown field \"path\""),
            std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","input":-1,"azimuth":0,"elevation":0,"distance":1,"pan_right":0,"pan_up":0})")
                .find("input"),
            std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","input":1,"azimuth":"0","elevation":0,"distance":1,"pan_right":0,"pan_up":0})")
                .find("not a number"),
            std::string::npos);
  EXPECT_NE(refusal(R"({"type":"open","path":"/etc/passwd"})").find("unknown type"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"settings","overlay":false,"render_feedback":true,"sparse":true,"size":"16384x16384"})")
                .find("not one of"),
            std::string::npos);
  EXPECT_NE(refusal(R"({"type":"settings","overlay":1,"render_feedback":true,"sparse":true,"size":"320x240"})")
                .find("overlay"),
            std::string::npos);
  EXPECT_NE(refusal(std::string(100000, '[')), "accepted");  // deep nesting: refused, no stack overflow
  EXPECT_NE(refusal(R"({"type":"save","x":1})").find("unknown field"), std::string::npos);
}

}  // namespace
}  // namespace sb::detail
