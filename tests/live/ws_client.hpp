#pragma once
// A Boost.Beast client for the live viewer's tests: plain HTTP GETs and a WebSocket.
#include <chrono>
#include <optional>
#include <string>
#include <utility>
// after <utility>: Boost 1.74 Asio uses std::exchange without including it
#include <boost/asio.hpp>
#include <boost/beast.hpp>

namespace sb::detail {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

inline int httpStatus(uint16_t port, const std::string& target) {
  net::io_context io;
  beast::tcp_stream stream(io);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  http::request<http::empty_body> request(http::verb::get, target, 11);
  request.set(http::field::host, "127.0.0.1");
  http::write(stream, request);
  beast::flat_buffer buffer;
  http::response<http::string_body> response;
  http::read(stream, buffer, response);
  return response.result_int();
}

// httpStatus, or 0 when the connection fails.
inline int httpStatusOrZero(uint16_t port, const std::string& target) {
  try {
    return httpStatus(port, target);
  } catch (const std::exception&) {
    return 0;
  }
}

struct Client {
  net::io_context io;
  websocket::stream<beast::tcp_stream> ws{io};
  explicit Client(uint16_t port, const std::string& token) {
    beast::get_lowest_layer(ws).connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    beast::get_lowest_layer(ws).socket().set_option(tcp::no_delay(true));  // as browsers do
    ws.handshake("127.0.0.1", "/ws?token=" + token);
  }
  // The next message within the timeout (text or binary, see ws.got_text()); nullopt on a
  // timeout or an error, after which the socket is not used again. Beast's tcp_stream
  // times out only asynchronous operations, hence async_read and run_for.
  std::optional<std::string> readFor(std::chrono::milliseconds timeout, beast::error_code* error = nullptr) {
    beast::flat_buffer buffer;
    std::optional<beast::error_code> result;
    ws.async_read(buffer, [&](beast::error_code ec, size_t) { result = ec; });
    io.restart();
    io.run_for(timeout);
    if (!result) {
      beast::get_lowest_layer(ws).cancel();
      io.restart();
      io.run();
    }
    if (error && result) *error = *result;
    if (!result || *result) return std::nullopt;
    return beast::buffers_to_string(buffer.data());
  }
  // Reads until the server closes; true when it did within a few seconds.
  bool closedByServer() {
    beast::error_code ec;
    while (readFor(std::chrono::seconds(10), &ec)) {}
    // A close frame, or (when the server closed first, as for a message over the limit) the socket gone.
    return ec == websocket::error::closed || ec == net::error::eof || ec == net::error::connection_reset ||
           ec == net::error::broken_pipe || ec == net::error::not_connected;
  }
};

}  // namespace sb::detail
