// WebServer on Boost.Beast: an acceptor, one HttpSession per connection that answers
// the page or upgrades /ws to a WsSession. Everything runs on the server's io thread;
// other threads reach it through net::post.
#include "live/web_server.hpp"

#include <optional>
#include <utility>
// after <utility>: Boost 1.74 Asio uses std::exchange without including it
#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <algorithm>
#include <deque>
#include <map>
#include <thread>

#include "sortboth/error.hpp"

namespace sb::detail {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

// Compares without leaking where the first difference is.
bool sameToken(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

// The value of `token` in a request target's query, or empty.
std::string_view queryToken(std::string_view target) {
  const size_t q = target.find('?');
  if (q == std::string_view::npos) return {};
  std::string_view query = target.substr(q + 1);
  while (!query.empty()) {
    const size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    if (pair.substr(0, 6) == "token=") return pair.substr(6);
    if (amp == std::string_view::npos) break;
    query.remove_prefix(amp + 1);
  }
  return {};
}

std::string_view targetPath(std::string_view target) { return target.substr(0, target.find('?')); }

}  // namespace

class WsSession;

struct WebServer::Impl {
  WebServerOptions options;
  WebServerHandlers handlers;
  int connections = 0;  // open HTTP and WebSocket sessions (io thread only); before io, which may end sessions
  net::io_context io{1};
  tcp::acceptor acceptor{io};
  uint16_t port = 0;
  std::map<uint64_t, std::weak_ptr<WsSession>> sessions;  // io thread only
  uint64_t nextClient = 1;
  net::steady_timer acceptPause{io};
  std::thread thread;

  void log(const std::string& line) const {
    if (handlers.log) handlers.log(line);
  }
  // A handler's failure ends that client, never the server's thread.
  template <typename Fn>
  bool call(uint64_t client, const char* what, Fn fn) {
    try {
      fn();
      return true;
    } catch (const std::exception& e) {
      log("live: client " + std::to_string(client) + " closed: " + what + ": " + e.what());
      return false;
    }
  }
  void accept();
};

// Counts a session while it lives, for the cap on connections.
struct ConnectionCount {
  explicit ConnectionCount(int& n) : count(n) { ++count; }
  ~ConnectionCount() { --count; }
  ConnectionCount(const ConnectionCount&) = delete;
  ConnectionCount& operator=(const ConnectionCount&) = delete;
  int& count;
};

constexpr int kMaxConnections = 64;
constexpr size_t kMaxQueuedMessages = 64;  // texts a client has not read; more and it is cut off

// One WebSocket client: reads text messages, writes queued frames and texts in order.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket socket, WebServer::Impl& server, uint64_t id)
      : ws_(std::move(socket)), server_(server), id_(id), counted_(server.connections) {}

  void accept(http::request<http::string_body> request) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(server_.options.maxMessageBytes);
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) { self->onAccept(ec); });
  }

  void send(std::shared_ptr<const std::string> bytes, bool isFrame, bool droppable) {
    if (closing_) return;
    if (isFrame && droppable) {  // stale frames waiting behind the one being written go
      const auto waiting = queue_.begin() + (writing_ ? 1 : 0);
      queue_.erase(std::remove_if(waiting, queue_.end(), [](const Outgoing& o) { return o.droppable; }), queue_.end());
    }
    if (queue_.size() >= kMaxQueuedMessages) return refuse("it does not read what it is sent");
    queue_.push_back({std::move(bytes), isFrame, isFrame && droppable});
    if (!writing_) writeNext();
  }

  // Ends this client with a close frame (after the write in progress, if any).
  void refuse(const std::string& why) {
    server_.log("live: client " + std::to_string(id_) + " closed: " + why);
    closing_ = true;
    forget();
    queue_.erase(queue_.begin() + (writing_ ? 1 : 0), queue_.end());
    if (!writing_) closeNow();
  }

  void shutDown() {
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
  }

 private:
  struct Outgoing {
    std::shared_ptr<const std::string> bytes;
    bool isFrame;    // binary
    bool droppable;  // a newer frame may replace it while it waits
  };

  void onAccept(beast::error_code ec) {
    if (ec) return server_.log("live: WebSocket handshake failed: " + ec.message());
    server_.sessions[id_] = weak_from_this();
    if (server_.handlers.connected && !server_.call(id_, "on connect", [&] { server_.handlers.connected(id_); }))
      return refuse("not served");
    read();
  }

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, size_t) { self->onRead(ec); });
  }

  void onRead(beast::error_code ec) {
    if (ec) {
      if (ec == websocket::error::message_too_big) {
        server_.log("live: client " + std::to_string(id_) + " closed: a message over " +
                    std::to_string(server_.options.maxMessageBytes) + " bytes");
      }
      return forget();
    }
    if (!ws_.got_text()) return refuse("a binary message (only JSON text is accepted)");
    const std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    try {
      if (server_.handlers.message) server_.handlers.message(id_, text);
    } catch (const std::exception& e) {
      return refuse(e.what());
    }
    read();
  }

  void writeNext() {
    if (queue_.empty()) return;
    writing_ = true;
    ws_.binary(queue_.front().isFrame);
    ws_.async_write(net::buffer(*queue_.front().bytes),
                    [self = shared_from_this()](beast::error_code ec, size_t) { self->onWrite(ec); });
  }

  void onWrite(beast::error_code ec) {
    writing_ = false;
    queue_.pop_front();
    if (ec) return forget();
    if (closing_) return closeNow();
    writeNext();
  }

  void closeNow() {
    ws_.async_close(websocket::close_code::policy_error, [self = shared_from_this()](beast::error_code) {});
  }

  void forget() {
    if (server_.sessions.erase(id_) > 0 && server_.handlers.disconnected)
      server_.call(id_, "on disconnect", [&] { server_.handlers.disconnected(id_); });
  }

  websocket::stream<beast::tcp_stream> ws_;
  WebServer::Impl& server_;
  uint64_t id_;
  beast::flat_buffer buffer_;
  std::deque<Outgoing> queue_;
  bool writing_ = false, closing_ = false;
  ConnectionCount counted_;
};

// One HTTP connection: the page, the WebSocket upgrade, or a refusal.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, WebServer::Impl& server)
      : stream_(std::move(socket)), server_(server), counted_(server.connections) {}

  void read() {
    parser_.emplace();
    parser_->header_limit(16 * 1024);
    parser_->body_limit(server_.options.maxMessageBytes);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, size_t) { self->onRead(ec); });
  }

 private:
  void onRead(beast::error_code ec) {
    if (ec) return;  // closed, timed out or not HTTP: nothing to answer
    http::request<http::string_body> request = parser_->release();
    const std::string_view target(request.target().data(), request.target().size());
    const bool authorised = sameToken(queryToken(target), server_.options.token) && !server_.options.token.empty();
    const std::string_view path = targetPath(target);
    if (!authorised) {
      request.keep_alive(false);  // no second try on this connection
      return respond(request, http::status::forbidden, "text/plain",
                     "403 forbidden: the URL needs the token it was printed with\n");
    }
    if (path == "/ws" && websocket::is_upgrade(request)) {
      stream_.expires_never();
      std::make_shared<WsSession>(stream_.release_socket(), server_, server_.nextClient++)->accept(std::move(request));
      return;
    }
    const auto asset = server_.options.assets.find(path);
    if (asset != server_.options.assets.end() && request.method() == http::verb::get)
      return respond(request, http::status::ok, asset->second.contentType.c_str(), asset->second.body);
    respond(request, http::status::not_found, "text/plain", "404 not found\n");
  }

  void respond(const http::request<http::string_body>& request, http::status status, const char* type,
               const std::string& body) {
    auto response = std::make_shared<http::response<http::string_body>>(status, request.version());
    response->set(http::field::server, "sortboth-live");
    response->set(http::field::content_type, type);
    response->set(http::field::cache_control, "no-store");
    response->set("X-Content-Type-Options", "nosniff");
    if (status == http::status::ok) response->set("Content-Security-Policy", server_.options.contentSecurityPolicy);
    response->keep_alive(request.keep_alive());
    response->body() = body;
    response->prepare_payload();
    http::async_write(stream_, *response, [self = shared_from_this(), response](beast::error_code ec, size_t) {
      if (ec || !response->keep_alive()) {
        beast::error_code ignored;
        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
        return;
      }
      self->read();
    });
  }

  beast::tcp_stream stream_;
  WebServer::Impl& server_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  ConnectionCount counted_;
};

void WebServer::Impl::accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (!acceptor.is_open()) return;
    if (ec) {  // out of file descriptors, say: pause instead of spinning
      log("live: accept failed: " + ec.message());
      acceptPause.expires_after(std::chrono::milliseconds(100));
      acceptPause.async_wait([this](beast::error_code) { accept(); });
      return;
    }
    beast::error_code ignored;
    if (connections >= kMaxConnections) {
      socket.close(ignored);
      log("live: refused a connection: " + std::to_string(kMaxConnections) + " are open");
    } else {
      socket.set_option(tcp::no_delay(true), ignored);  // Nagle would hold small messages back by up to a delayed ACK
      std::make_shared<HttpSession>(std::move(socket), *this)->read();
    }
    accept();
  });
}

WebServer::WebServer(WebServerOptions options, WebServerHandlers handlers) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->handlers = std::move(handlers);
  beast::error_code ec;
  const net::ip::address address = net::ip::make_address(impl_->options.bind, ec);
  if (ec) throw Error(ErrorCode::InvalidArgument, "--bind " + impl_->options.bind + " is not an IP address");
  const tcp::endpoint endpoint(address, impl_->options.port);
  tcp::acceptor& acceptor = impl_->acceptor;
  acceptor.open(endpoint.protocol(), ec);
  if (!ec) acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) acceptor.bind(endpoint, ec);
  if (!ec) acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    throw Error(ErrorCode::Io, "cannot listen on " + impl_->options.bind + ":" + std::to_string(impl_->options.port) +
                                   ": " + ec.message());
  }
  impl_->port = acceptor.local_endpoint().port();
  impl_->accept();
  impl_->thread = std::thread([impl = impl_.get()] {
    while (true) {  // a handler that throws past its session must not end the server
      try {
        impl->io.run();
        return;
      } catch (const std::exception& e) {
        impl->log(std::string("live: the web server caught: ") + e.what());
      }
    }
  });
}

WebServer::~WebServer() {
  net::post(impl_->io, [impl = impl_.get()] {
    beast::error_code ignored;
    impl->acceptor.close(ignored);
    for (auto& [id, weak] : impl->sessions)
      if (auto s = weak.lock()) s->shutDown();
  });
  // Sessions end once their sockets are closed; stop() is the backstop for any left.
  net::post(impl_->io, [impl = impl_.get()] { impl->io.stop(); });
  impl_->thread.join();
}

uint16_t WebServer::port() const { return impl_->port; }

void WebServer::sendFrame(uint64_t client, std::shared_ptr<const std::string> frame, bool droppable) {
  net::post(impl_->io, [impl = impl_.get(), client, frame = std::move(frame), droppable] {
    for (auto& [id, weak] : impl->sessions)
      if (client == 0 || id == client)
        if (auto s = weak.lock()) s->send(frame, true, droppable);
  });
}

void WebServer::sendText(uint64_t client, std::shared_ptr<const std::string> text) {
  net::post(impl_->io, [impl = impl_.get(), client, text = std::move(text)] {
    for (auto& [id, weak] : impl->sessions)
      if (client == 0 || id == client)
        if (auto s = weak.lock()) s->send(text, false, false);
  });
}

}  // namespace sb::detail
