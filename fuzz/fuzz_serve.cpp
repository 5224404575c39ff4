// libFuzzer target: `icutter serve`'s request handling from raw bytes: Beast's request
// parser (in one piece, where the socket front reads piece by piece), the target and
// headers made into a Request as the front makes them, the guard, and every route on a
// small demo document. The front's own connection logic is tested in serve_test_security. An answer must be a 2xx-4xx
// status, with a JSON error for a 4xx; a crash, an exception or a 5xx is a finding.
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <exception>
#include <memory>
#include <string>

#include "fuzz_support.h"
#include "http_request.h"
#include "server.h"

namespace {

namespace bhttp = boost::beast::http;
using namespace icutter;

serve::Server& server() {
  static std::unique_ptr<serve::Server> s = [] {
    serve::ServeOptions options;
    options.demo_resolution = 16;
    options.limits.max_upload_bytes = 1 << 16;
    options.limits.max_json_bytes = 1 << 16;
    auto made = std::make_unique<serve::Server>(options);
    made->open_demo();
    made->set_port(8080);  // the seed corpus's Host
    return made;
  }();
  return *s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  bhttp::request_parser<bhttp::string_body> parser;
  parser.eager(true);
  parser.header_limit(32 * 1024);
  parser.body_limit(server().largest_body());
  boost::beast::error_code ec;
  std::size_t used = 0;
  while (used < size && !parser.is_done() && !ec) used += parser.put(boost::asio::buffer(data + used, size - used), ec);
  if (!parser.is_done() && !ec) parser.put_eof(ec);
  if (!parser.is_header_done()) return 0;  // the front answers 400 or waits for more
  const auto& message = parser.get();
  serve::Request request;
  request.method = std::string(message.method_string());
  serve::parse_target(std::string_view(message.target().data(), message.target().size()), request);
  for (const auto& field : message)
    serve::add_header(request, std::string_view(field.name_string().data(), field.name_string().size()),
                      std::string_view(field.value().data(), field.value().size()));
  serve::Response response;
  try {
    if (std::optional<serve::Response> refusal = server().refuse(request)) {
      response = *refusal;
    } else {
      if (!parser.is_done()) return 0;  // the body is cut short: the front closes
      request.body = message.body();
      response = server().handle(std::move(request));
    }
  } catch (const std::exception& e) {
    fuzz::fail(std::string("the server threw: ") + e.what());
  }
  if (response.status < 200 || response.status >= 500)
    fuzz::fail("status " + std::to_string(response.status) + ": " + response.body.substr(0, 200));
  if (response.status >= 400) {
    try {
      const nlohmann::json error = nlohmann::json::parse(response.body).at("error");
      if (error.at("message").get<std::string>().empty()) fuzz::fail("an empty error message");
    } catch (const nlohmann::json::exception& e) {
      fuzz::fail(std::string("an error answer that is not the JSON error: ") + e.what());
    }
  }
  return 0;
}
