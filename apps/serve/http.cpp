#include "http.h"

#include <malloc.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <cctype>
#include <optional>

#include "http_request.h"

namespace icutter::serve {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace bhttp = beast::http;
using tcp = asio::ip::tcp;

struct HttpServer::Impl {
  Impl(Server& s, HttpOptions o) : server(s), options(o), acceptor(ioc), workers(o.workers) {}
  Server& server;
  HttpOptions options;
  std::atomic<int> connections{0};
  std::atomic<std::uint64_t> body_bytes{0};  // of the bodies being read or handled
  asio::io_context ioc;                      // one thread reads and writes every socket (listen())
  tcp::acceptor acceptor;
  asio::thread_pool workers;  // runs Server::handle
  std::optional<asio::steady_timer> retry;
};

namespace {

constexpr std::uint32_t kHeaderBytes = 32 * 1024;  // request line and headers (431 past it)
constexpr std::size_t kDrainBytes = 8 << 20;       // read and dropped after a refusal, so the client sees it
constexpr auto kWriteTimeout = std::chrono::seconds(120);
constexpr std::size_t kTrimAfterBytes = 1 << 20;
constexpr std::uint64_t kMinBodyRate = 64 << 10;  // bytes a second, on average, past body_timeout

// "16 MiB", "64 KiB", "100 bytes".
std::string size_text(std::uint64_t bytes) {
  if (bytes >= (1 << 20) && bytes % (1 << 20) == 0) return std::to_string(bytes >> 20) + " MiB";
  if (bytes >= (1 << 10) && bytes % (1 << 10) == 0) return std::to_string(bytes >> 10) + " KiB";
  return std::to_string(bytes) + " bytes";
}

class Connection : public std::enable_shared_from_this<Connection> {
 public:
  Connection(tcp::socket socket, HttpServer::Impl& impl) : stream_(std::move(socket)), impl_(impl) {
    ++impl_.connections;
  }
  ~Connection() {
    release();
    --impl_.connections;
  }

  void start() { read_header(impl_.options.header_timeout); }

  void refuse_busy() { send(error_response(503, "Busy", "the server has too many connections open; try again"), true); }

 private:
  void read_header(std::chrono::milliseconds timeout) {
    parser_.emplace();
    body_started_.reset();
    parser_->header_limit(kHeaderBytes);
    // Beast checks a declared length against the body limit as it reads the headers: the
    // largest any route takes until the route is known (on_header sets its own).
    parser_->body_limit(impl_.server.largest_body());
    stream_.expires_after(timeout);
    bhttp::async_read_header(stream_, buffer_, *parser_,
                             [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_header(ec); });
  }

  void on_header(beast::error_code ec) {
    if (ec == bhttp::error::header_limit)
      return send(error_response(431, "TooLarge", "the request's headers are over 32 KiB"), true);
    if (ec == bhttp::error::body_limit)
      return send(error_response(413, "TooLarge", "the request body is over the upload limit"), true);
    if (ec && ec.category() == bhttp::make_error_code(bhttp::error::bad_target).category() &&
        ec != bhttp::error::end_of_stream && ec != bhttp::error::partial_message)
      return send(error_response(400, "BadRequest", "the request could not be read: " + ec.message()), true);
    if (ec) return close();  // the client left, or sent no header within the deadline
    try {
      admit();
    } catch (const std::exception&) {
      send(error_response(400, "BadRequest", "the request could not be read"), true);
    }
  }

  // The request's headers are in: refuse it, answer it, or read its body.
  void admit() {
    const auto& header = parser_->get();
    request_ = Request{};
    request_.method = std::string(header.method_string());
    parse_target(std::string_view(header.target().data(), header.target().size()), request_);
    for (const auto& field : header)
      add_header(request_, std::string_view(field.name_string().data(), field.name_string().size()),
                 std::string_view(field.value().data(), field.value().size()));
    head_ = request_.method == "HEAD";
    if (std::optional<Response> refusal = impl_.server.refuse(request_)) return send(std::move(*refusal), true);

    const std::uint64_t limit = impl_.server.body_limit(request_);
    const auto too_large = [&] {
      return error_response(413, "TooLarge",
                            "the request body is over the limit of " + size_text(limit) + " for " + request_.path);
    };
    if (parser_->content_length() && *parser_->content_length() > limit) return send(too_large(), true);
    if (!reserve(parser_->content_length().value_or(0))) return send(too_much_at_once(), true);
    parser_->body_limit(limit);  // chunked bodies too
    if (parser_->is_done()) return dispatch();
    const auto expect = request_.headers.find("expect");
    if (expect != request_.headers.end() && beast::iequals(expect->second, "100-continue")) {
      auto go_on = std::make_shared<bhttp::response<bhttp::empty_body>>(bhttp::status::continue_, 11);
      stream_.expires_after(kWriteTimeout);
      return bhttp::async_write(stream_, *go_on, [self = shared_from_this(), go_on](beast::error_code e, std::size_t) {
        if (e) return self->close();
        self->read_body();
      });
    }
    read_body();
  }

  // The body piece by piece: a pause longer than body_timeout closes the connection, and
  // past that time the body must keep an average of kMinBodyRate (408: a trickle cannot
  // hold its slot for long).
  void read_body() {
    if (!body_started_) body_started_ = std::chrono::steady_clock::now();
    stream_.expires_after(impl_.options.body_timeout);
    bhttp::async_read_some(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec == bhttp::error::body_limit)
        return self->send(error_response(413, "TooLarge",
                                         "the request body is over the limit of " +
                                             size_text(self->impl_.server.body_limit(self->request_)) + " for " +
                                             self->request_.path),
                          true);
      if (ec == beast::error::timeout) return self->close();  // the stream has closed the socket already
      if (ec && ec.category() == bhttp::make_error_code(bhttp::error::bad_chunk).category())
        return self->send(error_response(400, "BadRequest", "the request body could not be read: " + ec.message()),
                          true);
      if (ec) return self->close();
      const std::size_t received = self->parser_->get().body().size();
      if (!self->reserve(received)) return self->send(too_much_at_once(), true);
      const auto allowed = self->impl_.options.body_timeout + std::chrono::milliseconds(received * 1000 / kMinBodyRate);
      if (std::chrono::steady_clock::now() - *self->body_started_ > allowed)
        return self->send(error_response(408, "Timeout", "the request body arrives too slowly"), true);
      if (!self->parser_->is_done()) return self->read_body();
      self->dispatch();
    });
  }

  // Counts `bytes` of this request's body against what all requests may hold at once.
  bool reserve(std::uint64_t bytes) {
    if (bytes <= reserved_) return true;
    const std::uint64_t more = bytes - reserved_;
    if (impl_.body_bytes.fetch_add(more) + more > impl_.options.max_body_bytes_in_flight) {
      impl_.body_bytes -= more;
      return false;
    }
    reserved_ = bytes;
    return true;
  }
  void release() {
    impl_.body_bytes -= reserved_;
    reserved_ = 0;
  }
  static Response too_much_at_once() {
    return error_response(503, "Busy", "the server is receiving too many large requests at once; try again");
  }

  void dispatch() {
    stream_.expires_never();
    request_.body = std::move(parser_->get().body());
    const bool close = !parser_->keep_alive();
    asio::post(impl_.workers, [self = shared_from_this(), close]() mutable {
      const bool large = self->request_.body.size() > kTrimAfterBytes;
      Response r;
      try {
        r = self->impl_.server.handle(std::move(self->request_));
      } catch (...) {
        r = error_response(500, "InternalError", "the request failed");
      }
      // Each worker's malloc arena keeps the peak of the largest request it parsed: give the
      // free pages back after a large one.
      if (large) ::malloc_trim(0);
      self->release();
      asio::post(self->stream_.get_executor(),
                 [self, close, r = std::move(r)]() mutable { self->send(std::move(r), close); });
    });
  }

  void send(Response r, bool close) {
    auto res = std::make_shared<bhttp::response<bhttp::string_body>>(static_cast<bhttp::status>(r.status), 11);
    res->set(bhttp::field::content_type, r.content_type);
    res->set(bhttp::field::cache_control, "no-store");
    res->set("X-Content-Type-Options", "nosniff");
    res->set("Content-Security-Policy", "frame-ancestors 'none'");
    res->set("X-Frame-Options", "DENY");
    res->set("Referrer-Policy", "no-referrer");
    if (!r.filename.empty()) res->set(bhttp::field::content_disposition, "attachment; filename=\"" + r.filename + "\"");
    for (const auto& [name, value] : r.headers) res->insert(name, value);
    res->keep_alive(!close);
    res->body() = std::move(r.body);
    res->prepare_payload();
    if (head_) res->body().clear();  // the length stays that of the body a GET gets
    stream_.expires_after(kWriteTimeout);
    bhttp::async_write(stream_, *res, [self = shared_from_this(), res, close](beast::error_code ec, std::size_t) {
      if (ec) return self->close();
      if (close) return self->linger();
      self->read_header(self->impl_.options.idle_timeout);
    });
  }

  // After a refusal the client may still be sending its body: read a little of it, so that
  // closing does not reset the connection before the client has read the answer.
  void linger() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    stream_.expires_after(std::chrono::seconds(2));
    drain();
  }

  void drain() {
    stream_.async_read_some(asio::buffer(scratch_), [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      self->drained_ += n;
      if (ec || self->drained_ > kDrainBytes) return self->close();
      self->drain();
    });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
    stream_.close();
  }

  beast::tcp_stream stream_;
  HttpServer::Impl& impl_;
  beast::flat_buffer buffer_{kHeaderBytes};
  std::optional<bhttp::request_parser<bhttp::string_body>> parser_;
  Request request_;
  bool head_ = false;
  std::array<char, 8192> scratch_;
  std::size_t drained_ = 0;
  std::optional<std::chrono::steady_clock::time_point> body_started_;
  std::uint64_t reserved_ = 0;  // bytes of impl_.body_bytes that are this request's
};

void accept(HttpServer::Impl& impl) {
  impl.acceptor.async_accept(impl.ioc, [&impl](beast::error_code ec, tcp::socket socket) {
    if (ec == asio::error::operation_aborted || !impl.acceptor.is_open()) return;
    if (ec) {  // out of file descriptors, say: try again a little later
      impl.retry.emplace(impl.ioc, std::chrono::milliseconds(100));
      impl.retry->async_wait([&impl](beast::error_code e) {
        if (!e) accept(impl);
      });
      return;
    }
    accept(impl);  // first: whatever happens to this connection, the next is taken
    try {
      auto connection = std::make_shared<Connection>(std::move(socket), impl);
      if (impl.connections > impl.options.max_connections)
        connection->refuse_busy();
      else
        connection->start();
    } catch (const std::exception&) {
      // Out of memory for one more connection: it is dropped, the others go on.
    }
  });
}

}  // namespace

HttpServer::HttpServer(Server& server, HttpOptions options) : impl_(std::make_unique<Impl>(server, options)) {
  // One largest upload and one largest JSON body always fit.
  const Limits& limits = server.options().limits;
  impl_->options.max_body_bytes_in_flight =
      std::max(options.max_body_bytes_in_flight, limits.max_upload_bytes + limits.max_json_bytes);
}

// The workers go before the io_context (the members' order in Impl): requests still queued
// are dropped, one being computed finishes, and its answer's handler is destroyed with the
// io_context, whose counters (connections, body_bytes) are declared before it.
HttpServer::~HttpServer() {
  stop();
  impl_->workers.stop();
  impl_->workers.join();
}

int HttpServer::bind(const std::string& host, int port) {
  beast::error_code ec;
  tcp::resolver resolver(impl_->ioc);
  const bool bracketed = host.size() > 2 && host.front() == '[' && host.back() == ']';  // "[::1]"
  const auto endpoints = resolver.resolve(bracketed ? host.substr(1, host.size() - 2) : host, std::to_string(port),
                                          tcp::resolver::numeric_service, ec);
  if (ec) return -1;
  for (const auto& entry : endpoints) {
    tcp::acceptor acceptor(impl_->ioc);
    acceptor.open(entry.endpoint().protocol(), ec);
    if (ec) continue;
    // SO_REUSEADDR only: SO_REUSEPORT would let a second server take half of the requests.
    acceptor.set_option(asio::socket_base::reuse_address(true), ec);
    acceptor.bind(entry.endpoint(), ec);
    if (!ec) acceptor.listen(asio::socket_base::max_listen_connections, ec);
    if (ec) continue;
    const int bound = acceptor.local_endpoint().port();
    impl_->acceptor = std::move(acceptor);
    impl_->server.set_port(bound);
    return bound;
  }
  return -1;
}

void HttpServer::listen() {
  if (!impl_->acceptor.is_open()) return;
  accept(*impl_);
  for (;;) {
    try {
      impl_->ioc.run();
      return;
    } catch (const std::exception&) {
      // A handler that threw lost its connection; the others go on.
    }
  }
}

void HttpServer::stop() {
  asio::post(impl_->ioc, [impl = impl_.get()] {
    beast::error_code ec;
    impl->acceptor.close(ec);
    impl->ioc.stop();
  });
}

}  // namespace icutter::serve
