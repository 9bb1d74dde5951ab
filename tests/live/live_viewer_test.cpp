// sb::LiveViewer's delivery rules with a stand-in renderer and Beast clients as pages:
// a first still, nothing while idle, the newest view wins, JPEG while moving and one PNG
// after, at most two frames in flight, the last page to send input drives, and Save.
#include "sortboth/live_viewer.hpp"

#include <gtest/gtest.h>
#include <stb_image.h>

#include <atomic>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "sortboth/builtin_scenes.hpp"
#include "sortboth/error.hpp"
#include "sortboth/image_io.hpp"
#include "ws_client.hpp"

namespace sb {
namespace {

using nlohmann::json;
namespace beast = boost::beast;
using Clock = std::chrono::steady_clock;

// Renders a flat colour from the camera, slowly enough that input piles up meanwhile.
struct StandInRenderer {
  std::mutex mutex;
  std::vector<FrameRequest> requests;
  std::chrono::milliseconds delay{40};
  bool refuseDense = false, refuseAll = false;
  std::atomic<int> attempts{0};

  ClusterFrame operator()(const Camera& camera, const FrameRequest& r) {
    ++attempts;
    std::this_thread::sleep_for(delay);
    if (refuseAll) throw Error(ErrorCode::InvalidArgument, "a frame this size does not fit in memory");
    if (refuseDense && r.sparse == false) throw Error(ErrorCode::InvalidArgument, "this schedule needs sparse pieces");
    {
      std::lock_guard lock(mutex);
      requests.push_back(r);
    }
    ClusterFrame frame{.image = Image(r.width, r.height)};
    const auto shade = static_cast<uint8_t>(std::abs(camera.view[0][0]) * 255.0f);
    for (uint64_t i = 0; i < frame.image.pixelCount(); ++i) {
      frame.image.bytes()[4 * i] = shade;
      frame.image.bytes()[4 * i + 3] = 255;
    }
    frame.stats.width = r.width;
    frame.stats.height = r.height;
    return frame;
  }
  size_t count() {
    std::lock_guard lock(mutex);
    return requests.size();
  }
};

struct Page {
  detail::Client client;
  json hello;
  Page(uint16_t port, const std::string& token) : client(port, token) { hello = json::parse(readText()); }

  std::string readText() {
    const auto text = client.readFor(std::chrono::seconds(20));
    if (!text) throw std::runtime_error("no message from the live viewer");
    return *text;
  }
  // The next frame's header (text messages on the way are skipped); nullopt on timeout.
  std::optional<json> nextFrame(std::chrono::milliseconds timeout = std::chrono::seconds(10),
                                std::string* image = nullptr) {
    while (true) {
      const auto bytes = client.readFor(timeout);
      if (!bytes) return std::nullopt;
      if (client.ws.got_text()) continue;
      const auto* b = reinterpret_cast<const uint8_t*>(bytes->data());
      const uint32_t n = b[0] | b[1] << 8 | b[2] << 16 | uint32_t(b[3]) << 24;
      if (image) *image = bytes->substr(4 + n);
      return json::parse(bytes->substr(4, n));
    }
  }
  void send(const json& j) { client.ws.write(detail::net::buffer(j.dump())); }
  void view(uint64_t input, float azimuth) {
    send({{"type", "view"},
          {"input", input},
          {"azimuth", azimuth},
          {"elevation", 10},
          {"distance", 1},
          {"pan_right", 0},
          {"pan_up", 0}});
  }
  void ack(const json& frame) { send({{"type", "ack"}, {"frame", frame["frame"]}}); }
};

struct LiveFixture : ::testing::Test {
  Scene scene = makeBuiltinScene("molecule", {.triangles = 500});
  StandInRenderer renderer;
  std::optional<LiveViewer> viewer;
  std::thread thread;
  std::filesystem::path saves =
      std::filesystem::temp_directory_path() / ("sb_live_saves_" + std::to_string(::getpid()));

  void start(LiveOptions options = {}) {
    options.port = 0;
    options.frameSizes = {{64, 48}, {32, 24}};
    options.saveDirectory = saves;
    options.log = [](const std::string&) {};
    viewer.emplace(
        scene, [this](const Camera& c, const FrameRequest& r) { return renderer(c, r); }, options);
    thread = std::thread([this] { viewer->run(); });
  }
  uint16_t port() const { return uint16_t(std::stoi(viewer->url().substr(viewer->url().rfind(':') + 1))); }
  std::string token() const { return viewer->url().substr(viewer->url().find("token=") + 6); }
  void TearDown() override {
    if (viewer) {
      viewer->stop();
      thread.join();
      viewer.reset();
    }
    std::filesystem::remove_all(saves);
  }
};

TEST_F(LiveFixture, TheFirstPageGetsOneStillAndNothingRendersWhileIdle) {
  start();
  EXPECT_EQ(renderer.count(), 0u);  // no page, no frames
  Page page(port(), token());
  EXPECT_EQ(page.hello["type"], "hello");
  EXPECT_EQ(page.hello["sizes"], json::array({"64x48", "32x24"}));
  std::string png;
  const auto first = page.nextFrame(std::chrono::seconds(10), &png);
  ASSERT_TRUE(first);
  EXPECT_EQ((*first)["kind"], "png");
  int w = 0, h = 0, channels = 0;
  stbi_uc* pixels =
      stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(png.data()), int(png.size()), &w, &h, &channels, 0);
  ASSERT_NE(pixels, nullptr);
  EXPECT_EQ(w, 64);
  EXPECT_EQ(h, 48);
  EXPECT_EQ(channels, 3);
  stbi_image_free(pixels);
  page.ack(*first);
  EXPECT_FALSE(page.nextFrame(std::chrono::milliseconds(800)));
  EXPECT_EQ(renderer.count(), 1u);
  EXPECT_EQ(viewer->framesRendered(), 1u);
}

TEST_F(LiveFixture, TheNewestViewWinsJpegWhileMovingThenOnePng) {
  start();
  Page page(port(), token());
  page.ack(*page.nextFrame());
  for (uint64_t i = 1; i <= 30; ++i) page.view(i, float(i));  // far faster than 40 ms frames
  std::vector<json> frames;
  while (frames.empty() || frames.back()["kind"] != "png") {
    const auto f = page.nextFrame();
    ASSERT_TRUE(f) << "no still after the input";
    page.ack(*f);
    frames.push_back(*f);
  }
  EXPECT_LT(frames.size(), 10u) << "queued views were replayed, not merged";
  EXPECT_EQ(frames.front()["kind"], "jpeg");
  EXPECT_EQ(frames.back()["input"], 30);
  EXPECT_FLOAT_EQ(frames.back()["view"]["azimuth"].get<float>(), 30.0f);
  EXPECT_FALSE(page.nextFrame(std::chrono::milliseconds(500))) << "a frame after the still";
}

TEST_F(LiveFixture, AtMostTwoFramesAreInFlightToThePage) {
  start({.maxFramesInFlight = 2});
  Page page(port(), token());
  page.ack(*page.nextFrame());
  const size_t before = renderer.count();
  for (uint64_t i = 1; i <= 8; ++i) {  // no acknowledgements from here on
    page.view(i, float(i));
    std::this_thread::sleep_for(std::chrono::milliseconds(60));
  }
  EXPECT_EQ(renderer.count() - before, 2u);
}

TEST_F(LiveFixture, TheLastPageToSendInputDrivesAndEveryPageWatches) {
  start();
  Page a(port(), token());
  a.ack(*a.nextFrame());
  Page b(port(), token());
  const auto repeat = b.nextFrame();  // a page that comes later gets the last frame at once
  ASSERT_TRUE(repeat);
  a.view(1, 100);
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  b.view(1, 200);
  for (Page* p : {&a, &b}) {
    json last;
    while (true) {
      const auto f = p->nextFrame();
      ASSERT_TRUE(f);
      p->ack(*f);
      last = *f;
      if (last["kind"] == "png") break;
    }
    EXPECT_FLOAT_EQ(last["view"]["azimuth"].get<float>(), 200.0f);
  }
}

TEST_F(LiveFixture, SaveWritesAnExrUnderAGeneratedName) {
  start();
  Page page(port(), token());
  page.ack(*page.nextFrame());
  page.send({{"type", "save"}});
  std::string saved;
  while (saved.empty()) {
    const json reply = json::parse(page.readText());
    if (reply.is_object() && reply.value("type", "") == "saved") saved = reply["file"];
  }
  EXPECT_EQ(saved.find('/'), std::string::npos);
  EXPECT_EQ(saved.substr(saved.size() - 4), ".exr");
  const Image image = readImage(saves / saved);
  EXPECT_EQ(image.width(), 64u);
  EXPECT_EQ(image.height(), 48u);
}

TEST_F(LiveFixture, ARefusedSettingIsRevertedAndThePageTold) {
  renderer.refuseDense = true;
  start();
  Page page(port(), token());
  page.ack(*page.nextFrame());
  page.send(
      {{"type", "settings"}, {"overlay", false}, {"render_feedback", true}, {"sparse", false}, {"size", "32x24"}});
  std::string error;
  while (error.empty()) {
    const json reply = json::parse(page.readText());
    if (reply.is_object() && reply.value("type", "") == "error") error = reply["message"];
  }
  EXPECT_NE(error.find("sparse"), std::string::npos);
  const auto f = page.nextFrame();  // the previous settings again
  ASSERT_TRUE(f);
  EXPECT_EQ((*f)["settings"]["sparse"], true);
  EXPECT_EQ((*f)["size"], "64x48");
}

TEST_F(LiveFixture, AFrameTheRendererRefusesIsNotRetriedForever) {
  renderer.refuseAll = true;
  start();
  Page page(port(), token());
  std::string error;
  while (error.empty()) {
    const json reply = json::parse(page.readText());
    if (reply.is_object() && reply.value("type", "") == "error") error = reply["message"];
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(renderer.attempts.load(), 1);  // once, until the page asks for something new
  page.view(1, 45);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_LE(renderer.attempts.load(), 3);  // the moving frame and the still, both refused
}

TEST_F(LiveFixture, SavesAreOnePerPageAtATime) {
  start();
  Page page(port(), token());
  page.ack(*page.nextFrame());
  for (int i = 0; i < 20; ++i) page.send({{"type", "save"}});
  // The first save must arrive; the other 19 requests fold into at most two more.
  bool saved = false;
  for (const auto deadline = Clock::now() + std::chrono::seconds(10); !saved && Clock::now() < deadline;) {
    const auto message = page.client.readFor(std::chrono::seconds(10));
    if (!message) break;
    saved = page.client.ws.got_text() && json::parse(*message)["type"] == "saved";
  }
  ASSERT_TRUE(saved) << "no save was acknowledged";
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  const auto files = std::distance(std::filesystem::directory_iterator(saves), std::filesystem::directory_iterator{});
  EXPECT_GE(files, 1);
  EXPECT_LE(files, 3);
}

TEST(LiveViewerOptions, BadOptionsAreRefused) {
  const Scene scene = makeBuiltinScene("molecule", {.triangles = 200});
  const auto render = [](const Camera&, const FrameRequest&) { return ClusterFrame{}; };
  EXPECT_THROW(LiveViewer(scene, render, {.port = 0, .frameSizes = {}}), Error);
  EXPECT_THROW(LiveViewer(scene, render, {.port = 0, .frameSizes = {{0, 10}}}), Error);
  EXPECT_THROW(LiveViewer(scene, render, {.port = 0, .jpegQuality = 0}), Error);
  EXPECT_THROW(LiveViewer(scene, render, {.port = 0, .movingScale = 0}), Error);
  EXPECT_THROW(LiveViewer(scene, {}, {.port = 0}), Error);
  EXPECT_THROW(LiveViewer(scene, render, {.port = 0, .startView = {0, 120, 1}}),
               Error);  // the page could not send it back
}

}  // namespace
}  // namespace sb
