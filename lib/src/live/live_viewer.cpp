// LiveViewer: the web server's thread records what the pages ask for (the newest view
// replaces older ones); run() renders when that changed, JPEG while input keeps coming,
// one PNG once it stops, and sleeps on a condition variable otherwise.
#include "sortboth/live_viewer.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <ctime>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>

#include "live/client_messages.hpp"
#include "live/frame_encoding.hpp"
#include "live/page_assets.hpp"
#include "live/web_server.hpp"
#include "sortboth/error.hpp"
#include "sortboth/image_io.hpp"
#include "support/stopwatch.hpp"

namespace sb {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

using detail::msSince;

std::string randomHex(size_t bytes) {
  std::random_device device;  // /dev/urandom
  std::string out;
  for (size_t i = 0; i < bytes; ++i) out += fmt::format("{:02x}", device() & 0xff);
  return out;
}

json viewJson(const OrbitView& v) {
  return {{"azimuth", v.azimuthDeg},
          {"elevation", v.elevationDeg},
          {"distance", v.distanceScale},
          {"pan_right", v.panRight},
          {"pan_up", v.panUp}};
}

// A frame on the wire: 4 bytes of header length (little-endian), the JSON header, the image.
std::shared_ptr<const std::string> frameMessage(const json& header, const std::string& image) {
  const std::string text = header.dump();
  auto out = std::make_shared<std::string>();
  const auto n = static_cast<uint32_t>(text.size());
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((n >> (8 * i)) & 0xff));
  *out += text;
  *out += image;
  return out;
}

std::shared_ptr<const std::string> textMessage(const json& j) { return std::make_shared<const std::string>(j.dump()); }

}  // namespace

struct LiveViewer::Impl {
  const Scene& scene;
  LiveRenderFunction render;
  LiveOptions options;
  std::vector<detail::FrameSizeChoice> sizes;
  std::string token;

  // What the pages want; guarded by mutex.
  struct Wanted {
    OrbitView view;
    uint64_t input = 0, firstInput = 0;  // newest input, and the oldest one since the last frame
    detail::SettingsInput settings;
    uint64_t version = 0;
    Clock::time_point lastInput{};
  };
  std::mutex mutex;
  std::condition_variable changed;
  Wanted wanted;
  uint64_t renderedVersion = 0, stillVersion = 0;
  uint64_t takenVersion = 0;          // the version the frame in progress renders
  std::deque<uint64_t> saveRequests;  // client ids
  uint64_t driver = 0;                // the page that sent input last
  uint32_t inFlight = 0;              // frames sent to the driver, not yet shown
  Clock::time_point lastSend{};
  std::shared_ptr<const std::string> lastFrame;  // for pages that connect later
  bool stopping = false;
  bool accepting = false;          // the server's handlers act only while this is true
  detail::SettingsInput lastGood;  // the settings of the last frame rendered
  uint32_t saves = 0;

  std::atomic<uint64_t> rendered{0};
  uint64_t sequence = 0;  // frame numbers on the wire (run() only)
  detail::JpegEncoder jpeg;
  std::unique_ptr<detail::WebServer> server;  // last: its thread calls into the rest

  Impl(const Scene& s, LiveRenderFunction r, LiveOptions o) : scene(s), render(std::move(r)), options(std::move(o)) {
    if (!render) throw Error(ErrorCode::InvalidArgument, "live viewer: no render function");
    if (options.frameSizes.empty()) throw Error(ErrorCode::InvalidArgument, "live viewer: no frame sizes to offer");
    for (const auto& [w, h] : options.frameSizes) {
      if (w == 0 || h == 0 || w > kMaxFrameSide || h > kMaxFrameSide)
        throw Error(ErrorCode::InvalidArgument,
                    "live viewer: frame size " + std::to_string(w) + "x" + std::to_string(h) + " is out of range");
      sizes.push_back({w, h});
    }
    if (options.jpegQuality < 1 || options.jpegQuality > 100)
      throw Error(ErrorCode::InvalidArgument, "live viewer: JPEG quality must be 1..100");
    if (!(options.movingScale > 0 && options.movingScale <= 1))
      throw Error(ErrorCode::InvalidArgument, "live viewer: the moving frame scale must be in (0, 1]");
    if (!(options.stillAfterSeconds >= 0) || options.maxFramesInFlight == 0)
      throw Error(ErrorCode::InvalidArgument, "live viewer: the still delay must be >= 0 s and frames in flight >= 1");
    if (!options.log) options.log = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
    token = options.token.empty() ? randomHex(16) : options.token;
    try {  // the page sends it back on R, so it must pass the checks a page's view does
      detail::checkViewInRange(options.startView);
    } catch (const Error& e) {
      throw Error(ErrorCode::InvalidArgument, std::string("live viewer: the start view: ") + e.what());
    }
    wanted.view = options.startView;
    wanted.settings = {
        .overlay = false, .renderFeedback = options.renderFeedback, .sparse = options.sparse, .size = sizes.front()};
    lastGood = wanted.settings;

    detail::WebServerOptions web{.bind = options.bind, .port = options.port, .token = token};
    web.assets = detail::livePageAssets(token);
    web.contentSecurityPolicy =
        "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' blob:; connect-src 'self'";
    server = std::make_unique<detail::WebServer>(
        std::move(web), detail::WebServerHandlers{
                            .connected = [this](uint64_t c) { onConnect(c); },
                            .message = [this](uint64_t c, std::string_view t) { onMessage(c, t); },
                            .disconnected = [this](uint64_t c) { onDisconnect(c); },
                            .log = options.log,
                        });
    std::lock_guard lock(mutex);
    accepting = true;
  }

  // Before the server goes: handlers that run after this return at once.
  void stopAccepting() {
    std::lock_guard lock(mutex);
    accepting = false;
  }

  // Server thread ------------------------------------------------------------------
  json helloJson() {
    json sizeList = json::array();
    for (const auto& s : sizes) sizeList.push_back(detail::sizeText(s));
    return {{"type", "hello"},
            {"mode", options.mode},
            {"layout", options.layout},
            {"schedule", options.schedule},
            {"sizes", sizeList},
            {"size", detail::sizeText(wanted.settings.size)},
            {"view", viewJson(wanted.view)},
            {"start_view", viewJson(options.startView)},
            {"settings",
             {{"overlay", wanted.settings.overlay},
              {"render_feedback", wanted.settings.renderFeedback},
              {"sparse", wanted.settings.sparse}}},
            {"still_after_ms", options.stillAfterSeconds * 1000},
            {"overlay_available", options.ownerOverlay}};
  }

  void onConnect(uint64_t client) {
    std::lock_guard lock(mutex);
    if (!accepting) return;
    server->sendText(client, textMessage(helloJson()));
    if (lastFrame) {
      server->sendFrame(client, lastFrame);
    } else if (wanted.version == 0) {
      ++wanted.version;  // the first page: a first (still) frame
      changed.notify_all();
    }
  }

  void onDisconnect(uint64_t client) {
    std::lock_guard lock(mutex);
    std::erase(saveRequests, client);
    if (client == driver) {
      driver = 0;
      inFlight = 0;
    }
    changed.notify_all();
  }

  void onMessage(uint64_t client, std::string_view text) {
    const detail::ClientMessage message =
        detail::parseClientMessage(text, sizes);  // throws: the server closes this client
    std::lock_guard lock(mutex);
    if (!accepting) return;
    if (std::holds_alternative<detail::AckInput>(message)) {
      if (client == driver && inFlight > 0) --inFlight;
    } else if (std::holds_alternative<detail::SaveInput>(message)) {
      if (std::find(saveRequests.begin(), saveRequests.end(), client) == saveRequests.end())
        saveRequests.push_back(client);  // one each
    } else {
      if (client != driver) {  // the last page to send input drives
        driver = client;
        inFlight = 0;
      }
      if (const auto* view = std::get_if<detail::ViewInput>(&message)) {
        if (wanted.version == takenVersion) wanted.firstInput = view->input;  // the first input the next frame shows
        wanted.view = view->view;
        wanted.input = view->input;
        wanted.lastInput = Clock::now();
      } else {
        wanted.settings = std::get<detail::SettingsInput>(message);
      }
      ++wanted.version;
    }
    changed.notify_all();
  }

  // run() --------------------------------------------------------------------------
  enum class Work { None, Moving, Still, Save };

  // What to do now; with the lock held.
  Work nextWork(Clock::time_point now) {
    if (!saveRequests.empty()) return Work::Save;
    if (inFlight >= options.maxFramesInFlight) {
      if (now - lastSend < std::chrono::seconds(1)) return Work::None;
      inFlight = 0;  // acknowledgements lost (a page in the background): go on
    }
    const bool moving = now - wanted.lastInput < std::chrono::duration<double>(options.stillAfterSeconds);
    if (moving && wanted.version != renderedVersion) return Work::Moving;
    if (!moving && stillVersion != wanted.version) return Work::Still;
    return Work::None;
  }

  void run() {
    std::unique_lock lock(mutex);
    while (!stopping) {
      const Clock::time_point now = Clock::now();
      const Work work = nextWork(now);
      if (work == Work::None) {
        const auto stillAt = wanted.lastInput + std::chrono::duration_cast<Clock::duration>(
                                                    std::chrono::duration<double>(options.stillAfterSeconds));
        if (stillVersion != wanted.version && stillAt > now) {
          changed.wait_until(lock, stillAt);
        } else if (inFlight >= options.maxFramesInFlight) {
          changed.wait_until(lock, lastSend + std::chrono::seconds(1));
        } else {
          changed.wait(lock);
        }
        continue;
      }
      const Wanted snapshot = wanted;
      takenVersion = snapshot.version;
      uint64_t saveFor = 0;
      if (work == Work::Save) {
        saveFor = saveRequests.front();
        saveRequests.pop_front();
      }
      lock.unlock();
      const std::shared_ptr<const std::string> message = renderAndEncode(snapshot, work, saveFor);
      lock.lock();
      if (!message) continue;    // refused by the renderer: the pages were told
      if (work == Work::Save) {  // only to the page that asked; the others keep their view
        server->sendFrame(saveFor, message, /*droppable=*/false);  // the page offers exactly this frame
        continue;
      }
      renderedVersion = snapshot.version;
      if (work == Work::Still) stillVersion = snapshot.version;
      if (driver != 0) ++inFlight;
      lastSend = Clock::now();
      lastFrame = message;
      server->sendFrame(0, message);
    }
  }

  std::shared_ptr<const std::string> renderAndEncode(const Wanted& w, Work work, uint64_t saveFor) {
    const bool still = work != Work::Moving;
    const detail::FrameSizeChoice full = w.settings.size;
    const float scale = still ? 1.0f : options.movingScale;
    const uint32_t width = std::max(1u, uint32_t(float(full.width) * scale)),
                   height = std::max(1u, uint32_t(float(full.height) * scale));
    const bool overlay = w.settings.overlay && work != Work::Save;
    const Camera camera = Camera::orbit(scene.bounds, w.view, float(width) / float(height));
    ClusterFrame frame;
    try {
      frame = render(camera, FrameRequest{.width = width,
                                          .height = height,
                                          .overlay = overlay,
                                          .sparse = w.settings.sparse,
                                          .renderFeedback = w.settings.renderFeedback});
    } catch (const Error& e) {
      if (e.code() != ErrorCode::InvalidArgument) throw;
      std::lock_guard lock(mutex);
      server->sendText(0, textMessage({{"type", "error"}, {"message", e.what()}}));
      const bool settingsChanged = w.settings != lastGood;
      options.log(std::string("live: the renderer refused ") + (settingsChanged ? "these settings: " : "this frame: ") +
                  e.what());
      if (settingsChanged) {
        wanted.settings = lastGood;  // back to what rendered last
        ++wanted.version;
      } else {  // not the settings (the first frame, a size too large for memory): wait for new input
        renderedVersion = stillVersion = w.version;
      }
      return nullptr;
    }
    lastGood = w.settings;
    ++rendered;
    std::string saved;
    if (work == Work::Save) saved = save(frame.image, saveFor);
    const Image& shown = overlay && frame.overlay ? *frame.overlay : frame.image;
    const auto encodeStart = Clock::now();
    const std::string bytes = still ? detail::encodePng(shown) : jpeg.encode(shown, options.jpegQuality);
    const double encodeMs = msSince(encodeStart);

    const FrameStats& s = frame.stats;
    std::vector<double> renderMs;
    for (const NodeFrameStats& n : s.nodes) renderMs.push_back(n.renderMs);
    json header{{"frame", ++sequence},
                {"kind", still ? "png" : "jpeg"},
                {"width", width},
                {"height", height},
                {"size", detail::sizeText(full)},
                {"input", w.input},
                {"first_input", w.firstInput},
                {"view", viewJson(w.view)},
                {"overlay", overlay},
                {"settings",
                 {{"overlay", w.settings.overlay},
                  {"render_feedback", w.settings.renderFeedback},
                  {"sparse", w.settings.sparse}}},
                {"frame_ms", s.frameMs},
                {"encode_ms", encodeMs},
                {"input_age_ms", msSince(w.lastInput)},  // the newest input's arrival here to this frame sent
                {"node_render_ms", renderMs},
                {"imbalance", renderTimeImbalance(renderMs)},
                {"bytes",
                 {{"client_to_heads", s.bytesClientToHeads},
                  {"heads_to_nodes", s.bytesHeadsToNodes},
                  {"inside_clusters", s.bytesInsideClusters},
                  {"to_display", s.bytesToDisplay}}},
                {"image_bytes", bytes.size()},
                {"rendered", rendered.load()}};
    if (!saved.empty()) header["saved"] = saved;
    return frameMessage(header, bytes);
  }

  // Writes the frame as EXR under a name of our own, atomically; tells the page which.
  std::string save(const Image& image, uint64_t client) {
    const std::time_t t = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&t, &utc);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &utc);
    const std::string name = fmt::format("live-{}-{:04d}.exr", stamp, ++saves);
    try {
      std::filesystem::create_directories(options.saveDirectory);
      writeImage(options.saveDirectory / name, image);
    } catch (const std::exception& e) {
      options.log(std::string("live: save failed: ") + e.what());
      server->sendText(client, textMessage({{"type", "error"}, {"message", std::string("save failed: ") + e.what()}}));
      return {};
    }
    options.log("live: saved " + (options.saveDirectory / name).string());
    server->sendText(client, textMessage({{"type", "saved"}, {"file", name}}));
    return name;
  }
};

LiveViewer::LiveViewer(const Scene& scene, LiveRenderFunction render, LiveOptions options)
    : impl_(std::make_unique<Impl>(scene, std::move(render), std::move(options))) {}

LiveViewer::~LiveViewer() {
  impl_->stopAccepting();
  impl_->server.reset();  // its thread stops before the rest goes
}

std::string LiveViewer::url() const {
  const std::string host =
      impl_->options.bind.find(':') != std::string::npos ? "[" + impl_->options.bind + "]" : impl_->options.bind;
  return "http://" + host + ":" + std::to_string(impl_->server->port()) + "/?token=" + impl_->token;
}

void LiveViewer::run() { impl_->run(); }

void LiveViewer::stop() {
  std::lock_guard lock(impl_->mutex);
  impl_->stopping = true;
  impl_->changed.notify_all();
}

uint64_t LiveViewer::framesRendered() const { return impl_->rendered.load(); }

}  // namespace sb
