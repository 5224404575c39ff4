// Boost.Beast in front of serve::Server. Sockets are read asynchronously, so a slow client
// holds a connection slot, never a worker; every request must send its headers within a
// deadline and its body within the limits the Server gives (chunked bodies count too);
// the guard's refusal is sent before a body is read. Complete requests go to a small pool
// of workers (Server::handle); every answer carries nosniff, frame-ancestors 'none' and
// no-referrer headers.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>

#include "server.h"

namespace icutter::serve {

struct HttpOptions {
  std::chrono::milliseconds header_timeout{10'000};     // from the first byte of a request to its blank line
  std::chrono::milliseconds body_timeout{30'000};       // the body's longest pause
  std::chrono::milliseconds idle_timeout{15'000};       // a kept-alive connection with no request
  int max_connections = 256;                            // more get 503 at once
  int workers = 8;                                      // requests computed at the same time
  std::uint64_t max_body_bytes_in_flight = 1ull << 30;  // all bodies being read or handled (503 past it)
};

class HttpServer {
 public:
  explicit HttpServer(Server& server, HttpOptions options = {});
  ~HttpServer();
  // Binds host:port (port 0: any free port), tells the server its port; returns the port,
  // or -1 when it cannot bind.
  int bind(const std::string& host, int port);
  void listen();  // blocks until stop()
  void stop();    // from any thread

  struct Impl;  // in http.cpp

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace icutter::serve
