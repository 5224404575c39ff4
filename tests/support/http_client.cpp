#include "support/http_client.h"

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <cctype>

namespace icutter::test {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace bhttp = beast::http;
using tcp = asio::ip::tcp;

std::string HttpAnswer::header(const std::string& name) const {
  const auto it = headers.find(name);
  return it == headers.end() ? "" : it->second;
}

std::string request_bytes(const std::string& method, const std::string& target, int port, const Headers& headers,
                          const std::string& body) {
  std::string out = method + " " + target + " HTTP/1.1\r\n";
  bool host = false, length = false;
  for (const auto& [name, value] : headers) {
    std::string lower = name;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    host |= lower == "host";
    length |= lower == "content-length" || lower == "transfer-encoding";
    if (!value.empty()) out += name + ": " + value + "\r\n";
  }
  if (!host) out += "Host: 127.0.0.1:" + std::to_string(port) + "\r\n";
  if (!length && (!body.empty() || method == "POST")) out += "Content-Length: " + std::to_string(body.size()) + "\r\n";
  return out + "\r\n" + body;
}

struct HttpConnection::Impl {
  asio::io_context ioc;
  beast::tcp_stream stream{ioc};
  beast::flat_buffer buffer;
  bool ok = false;

  // Runs the io_context until the operation started by `start` has finished.
  template <class Start>
  beast::error_code run(std::chrono::milliseconds timeout, Start&& start) {
    beast::error_code result = asio::error::would_block;
    stream.expires_after(timeout);
    start(result);
    ioc.restart();
    ioc.run();
    return result;
  }
};

HttpConnection::HttpConnection(int port) : impl_(std::make_unique<Impl>()) {
  const tcp::endpoint endpoint(asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port));
  const beast::error_code ec = impl_->run(std::chrono::seconds(10), [&](beast::error_code& result) {
    impl_->stream.async_connect(endpoint, [&result](beast::error_code e) { result = e; });
  });
  impl_->ok = !ec;
}

HttpConnection::~HttpConnection() = default;

bool HttpConnection::connected() const {
  return impl_->ok;
}

bool HttpConnection::send(const std::string& bytes, std::chrono::milliseconds timeout) {
  if (!impl_->ok) return false;
  const beast::error_code ec = impl_->run(timeout, [&](beast::error_code& result) {
    asio::async_write(impl_->stream, asio::buffer(bytes), [&result](beast::error_code e, std::size_t) { result = e; });
  });
  return !ec;  // the server may have answered before it took every byte: read() can still tell
}

std::optional<HttpAnswer> HttpConnection::read(std::chrono::milliseconds timeout, bool head) {
  if (!impl_->ok) return std::nullopt;
  bhttp::response_parser<bhttp::string_body> parser;
  parser.skip(head);
  parser.body_limit(1ull << 33);
  const beast::error_code ec = impl_->run(timeout, [&](beast::error_code& result) {
    bhttp::async_read(impl_->stream, impl_->buffer, parser,
                      [&result](beast::error_code e, std::size_t) { result = e; });
  });
  if (ec) {
    impl_->ok = false;
    return std::nullopt;
  }
  const auto& message = parser.get();
  HttpAnswer answer;
  answer.status = static_cast<int>(message.result_int());
  for (const auto& field : message) {
    std::string name(field.name_string());
    for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    std::string& value = answer.headers[name];
    value += value.empty() ? std::string(field.value()) : ", " + std::string(field.value());
  }
  answer.body = message.body();
  if (!message.keep_alive()) impl_->ok = false;
  return answer;
}

bool HttpConnection::closed_within(std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  char scratch[4096];
  while (std::chrono::steady_clock::now() < end) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
    const beast::error_code ec = impl_->run(left, [&](beast::error_code& result) {
      impl_->stream.async_read_some(asio::buffer(scratch), [&result](beast::error_code e, std::size_t) { result = e; });
    });
    if (ec == beast::error::timeout) return false;
    if (ec) {
      impl_->ok = false;
      return true;  // end of stream or reset
    }
  }
  return false;
}

std::optional<HttpAnswer> HttpClient::request(const std::string& method, const std::string& target,
                                              const Headers& headers, const std::string& body) {
  Headers all = headers_;
  for (const auto& [k, v] : headers) all[k] = v;
  const std::string bytes = request_bytes(method, target, port_, all, body);
  for (int attempt = 0; attempt < 2; ++attempt) {
    const bool reused = connection_ && connection_->connected();
    if (!reused) connection_ = std::make_unique<HttpConnection>(port_);
    if (!connection_->connected()) return std::nullopt;
    const auto start = std::chrono::steady_clock::now();
    if (connection_->send(bytes))
      if (std::optional<HttpAnswer> answer = connection_->read(timeout_, method == "HEAD")) return answer;
    connection_.reset();
    // Only a kept-alive connection that the server had closed meanwhile (it fails at once)
    // is worth a second try; a request that timed out may have been carried out.
    if (!reused || std::chrono::steady_clock::now() - start > std::chrono::seconds(1)) break;
  }
  return std::nullopt;
}

std::optional<HttpAnswer> HttpClient::get(const std::string& target, const Headers& headers) {
  return request("GET", target, headers, "");
}

std::optional<HttpAnswer> HttpClient::post(const std::string& target, const std::string& body, const std::string& type,
                                           const Headers& headers) {
  Headers all = headers;
  if (!all.count("Content-Type")) all["Content-Type"] = type;
  return request("POST", target, all, body);
}

}  // namespace icutter::test
