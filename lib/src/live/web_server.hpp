#pragma once
// The live viewer's HTTP and WebSocket endpoint (Boost.Beast, on one thread of its own):
// GET /?token=T serves the page (and its assets), GET /ws?token=T opens the socket;
// anything without the token gets 403, any other path 404: no client-given path is opened.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>

namespace sb::detail {

struct WebServerOptions {
  std::string bind = "127.0.0.1";
  uint16_t port = 0;  ///< 0: a free port
  std::string token;
  struct Asset {
    std::string contentType, body;
  };
  std::map<std::string, Asset, std::less<>> assets;  ///< by path: "/" (the page) and what it loads
  std::string contentSecurityPolicy;                 ///< sent with every asset
  size_t maxMessageBytes = 64 * 1024;
};

/// Called on the server's thread. A handler that throws closes that client's socket with
/// a log line; the others go on.
struct WebServerHandlers {
  std::function<void(uint64_t client)> connected;
  std::function<void(uint64_t client, std::string_view text)> message;
  std::function<void(uint64_t client)> disconnected;
  std::function<void(const std::string& line)> log;
};

class WebServer {
 public:
  /// Binds and starts serving; throws sb::Error(Io) when it cannot bind.
  WebServer(WebServerOptions options, WebServerHandlers handlers);
  /// Closes every socket and joins the thread.
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  uint16_t port() const;
  /// Thread-safe. A frame (binary) to one client (0: to all). A droppable frame still
  /// queued for a client and not yet being written is dropped for a newer droppable one.
  void sendFrame(uint64_t client, std::shared_ptr<const std::string> frame, bool droppable = true);
  /// Thread-safe. A text message to one client (0: to all); never dropped.
  void sendText(uint64_t client, std::shared_ptr<const std::string> text);

  struct Impl;  // public for the sessions in the .cpp, which define and use it

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace sb::detail
