// The live viewer's web server against a Boost.Beast client: the token, paths that are
// never opened, and hostile socket messages that close only their own socket.
#include "live/web_server.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>
// after <utility>: Boost 1.74 Asio uses std::exchange without including it
#include <boost/asio.hpp>
#include <boost/beast.hpp>

#include "sortboth/error.hpp"
#include "ws_client.hpp"

namespace sb::detail {
namespace {

const std::string kToken = "0123456789abcdef";

// A server whose handler refuses anything but {"ok":true} and records the rest.
struct TestServer {
  std::mutex mutex;
  std::vector<std::string> messages, logLines;
  std::atomic<int> connected{0}, disconnected{0};
  std::optional<WebServer> server;

  TestServer() {
    WebServerOptions options{.port = 0, .token = kToken};
    options.assets["/"] = {"text/html", "<p>page</p>"};
    server.emplace(std::move(options), WebServerHandlers{
                                           .connected = [this](uint64_t) { ++connected; },
                                           .message =
                                               [this](uint64_t, std::string_view text) {
                                                 if (text != R"({"ok":true})")
                                                   throw Error(ErrorCode::InvalidArgument, "bad message");
                                                 std::lock_guard lock(mutex);
                                                 messages.emplace_back(text);
                                               },
                                           .disconnected = [this](uint64_t) { ++disconnected; },
                                           .log =
                                               [this](const std::string& line) {
                                                 std::lock_guard lock(mutex);
                                                 logLines.push_back(line);
                                               },
                                       });
  }
  uint16_t port() { return server->port(); }
};

TEST(LiveWebServer, TheTokenIsRequiredAndNoOtherPathIsServed) {
  TestServer t;
  EXPECT_EQ(httpStatus(t.port(), "/?token=" + kToken), 200);
  EXPECT_EQ(httpStatus(t.port(), "/"), 403);
  EXPECT_EQ(httpStatus(t.port(), "/?token=" + kToken.substr(1)), 403);
  EXPECT_EQ(httpStatus(t.port(), "/?token=" + kToken + "0"), 403);
  EXPECT_EQ(httpStatus(t.port(), "/ws"), 403);
  EXPECT_EQ(httpStatus(t.port(), "/../../etc/passwd?token=" + kToken), 404);
  EXPECT_EQ(httpStatus(t.port(), "/etc/passwd?token=" + kToken), 404);
  EXPECT_THROW(Client(t.port(), "wrong"), beast::system_error);  // the upgrade is refused with 403
}

TEST(LiveWebServer, AHostileSocketIsClosedAndTheOthersKeepWorking) {
  TestServer t;
  Client good(t.port(), kToken);
  const std::vector<std::pair<std::string, bool>> hostile{
      {std::string(70 * 1024, 'x'), false}, {"not json", false}, {"\x01\x02", true}, {R"({"ok":false})", false}};
  for (const auto& [payload, binary] : hostile) {
    Client bad(t.port(), kToken);
    bad.ws.binary(binary);
    beast::error_code ec;
    bad.ws.write(net::buffer(payload), ec);  // the server may close before 70 KiB are written
    EXPECT_TRUE(ec || bad.closedByServer()) << payload.substr(0, 20);
  }
  good.ws.write(net::buffer(std::string(R"({"ok":true})")));
  // The good client still gets what the server sends it.
  t.server->sendText(0, std::make_shared<const std::string>("hi"));
  beast::flat_buffer buffer;
  good.ws.read(buffer);
  EXPECT_EQ(beast::buffers_to_string(buffer.data()), "hi");
  for (int wait = 0; wait < 1000 && t.messages.empty(); ++wait)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::lock_guard lock(t.mutex);
  EXPECT_EQ(t.messages.size(), 1u);
  size_t closed = 0;
  for (const std::string& line : t.logLines) closed += line.find("closed:") != std::string::npos ? 1 : 0;
  EXPECT_EQ(closed, hostile.size());
}

TEST(LiveWebServer, FramesGoToEveryClientAndStaleOnesAreDropped) {
  TestServer t;
  Client a(t.port(), kToken), b(t.port(), kToken);
  while (t.connected < 2) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  for (int f = 0; f < 50; ++f)
    t.server->sendFrame(0, std::make_shared<const std::string>(std::to_string(f) + std::string(200000, 'f')));
  for (Client* c : {&a, &b}) {
    int last = -1, received = 0;
    while (last != 49) {
      beast::flat_buffer buffer;
      c->ws.read(buffer);
      const int f = std::stoi(beast::buffers_to_string(buffer.data()).substr(0, 2));
      EXPECT_GT(f, last);  // in order, never an older frame after a newer one
      last = f;
      ++received;
    }
    EXPECT_LE(received, 50);
  }
}

TEST(LiveWebServer, ConnectionsAreCappedAndRefusalsClosed) {
  TestServer t;
  net::io_context io;
  std::vector<tcp::socket> idle;
  for (int i = 0; i < 70; ++i) {  // idle connections that never send a request
    idle.emplace_back(io);
    idle.back().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), t.port()));
  }
  // Past the cap the server closes new connections at once: a read sees the end.
  beast::error_code ec;
  char byte;
  idle.back().read_some(net::buffer(&byte, 1), ec);
  EXPECT_TRUE(ec == net::error::eof || ec == net::error::connection_reset) << ec.message();
  idle.clear();
  // Once they are gone it serves again; and a 403 closes its connection.
  for (int wait = 0; wait < 200 && httpStatusOrZero(t.port(), "/?token=" + kToken) != 200; ++wait)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(httpStatus(t.port(), "/?token=" + kToken), 200);
  beast::tcp_stream stream(io);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), t.port()));
  http::request<http::empty_body> request(http::verb::get, "/", 11);
  request.keep_alive(true);
  http::write(stream, request);
  beast::flat_buffer buffer;
  http::response<http::string_body> response;
  http::read(stream, buffer, response);
  EXPECT_EQ(response.result_int(), 403);
  EXPECT_FALSE(response.keep_alive());
}

TEST(LiveWebServer, ABusyAddressIsAClearError) {
  TestServer t;
  WebServerOptions options{.port = t.port(), .token = kToken};
  try {
    WebServer second(std::move(options), {});
    FAIL() << "bound twice";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Io);
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1:"), std::string::npos);
  }
  EXPECT_THROW(WebServer(WebServerOptions{.bind = "not-an-address", .token = kToken}, {}), Error);
}

}  // namespace
}  // namespace sb::detail
