// A small HTTP/1.1 client for the server tests (Boost.Beast over loopback): whole requests
// as a browser or curl sends them, and raw bytes as an attacker does.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>

namespace icutter::test {

struct HttpAnswer {
  int status = 0;
  std::map<std::string, std::string> headers;  // names in lower case
  std::string body;
  std::string header(const std::string& name) const;  // empty when absent
};

using Headers = std::map<std::string, std::string>;

// The bytes of a request: Host 127.0.0.1:port unless `headers` has one ("" drops it),
// Content-Length for a body.
std::string request_bytes(const std::string& method, const std::string& target, int port, const Headers& headers = {},
                          const std::string& body = "");

// One connection to 127.0.0.1:port.
class HttpConnection {
 public:
  explicit HttpConnection(int port);
  ~HttpConnection();
  bool connected() const;
  bool send(const std::string& bytes, std::chrono::milliseconds timeout = std::chrono::seconds(30));
  // The next answer, or nothing when the connection closed or nothing came in time; `head`:
  // the answer to a HEAD request (headers only).
  std::optional<HttpAnswer> read(std::chrono::milliseconds timeout = std::chrono::seconds(60), bool head = false);
  // Whether the server closes the connection within `timeout` (reading and dropping bytes).
  bool closed_within(std::chrono::milliseconds timeout);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Requests over one kept-alive connection, made again when the server closed it.
class HttpClient {
 public:
  explicit HttpClient(int port, Headers headers = {}) : port_(port), headers_(std::move(headers)) {}
  void set_timeout(std::chrono::milliseconds timeout) { timeout_ = timeout; }
  std::optional<HttpAnswer> get(const std::string& target, const Headers& headers = {});
  std::optional<HttpAnswer> post(const std::string& target, const std::string& body,
                                 const std::string& type = "application/json", const Headers& headers = {});
  std::optional<HttpAnswer> request(const std::string& method, const std::string& target, const Headers& headers,
                                    const std::string& body);

 private:
  int port_;
  Headers headers_;
  std::chrono::milliseconds timeout_{60'000};
  std::unique_ptr<HttpConnection> connection_;
};

}  // namespace icutter::test
