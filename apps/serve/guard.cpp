#include "guard.h"

#include <algorithm>
#include <cctype>

#include "server.h"

namespace icutter::serve {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

// "[::1]" for "::1": IPv6 addresses are written in brackets in Host and Origin.
std::string bracketed(const std::string& host) {
  if (host.find(':') != std::string::npos && host.front() != '[') return "[" + host + "]";
  return host;
}

// Splits "name[:port]" ("[v6]:port" too); false when it is malformed.
bool split_host(const std::string& text, std::string& name, int& port) {
  port = -1;
  std::string rest;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string::npos) return false;
    name = text.substr(0, close + 1);
    rest = text.substr(close + 1);
  } else {
    const auto colon = text.find(':');
    name = text.substr(0, colon);
    rest = colon == std::string::npos ? "" : text.substr(colon);
  }
  if (!rest.empty()) {
    if (rest.front() != ':' || rest.size() < 2 || rest.size() > 6) return false;
    port = 0;
    for (std::size_t i = 1; i < rest.size(); ++i) {
      if (!std::isdigit(static_cast<unsigned char>(rest[i]))) return false;
      port = port * 10 + (rest[i] - '0');
    }
  }
  name = lower(name);
  if (!name.empty() && name.back() == '.') name.pop_back();  // "localhost." is localhost
  return !name.empty();
}

bool is_loopback_ipv4(const std::string& name) {
  if (name.rfind("127.", 0) != 0) return false;
  int dots = 0;
  for (char c : name) {
    if (c == '.')
      ++dots;
    else if (!std::isdigit(static_cast<unsigned char>(c)))
      return false;
  }
  return dots == 3;
}

// A header's value (names are lower case in Request::headers); empty when absent.
const std::string& header(const Request& request, const std::string& name) {
  static const std::string none;
  const auto it = request.headers.find(name);
  return it == request.headers.end() ? none : it->second;
}

// The media type of a Content-Type value, lower case, without parameters.
std::string media_type(const std::string& content_type) {
  return lower(trim(content_type.substr(0, content_type.find(';'))));
}

// Equal strings, in time that does not depend on where they differ.
bool same_secret(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i % (b.size() + 1)]);
  return diff == 0;
}

}  // namespace

bool is_loopback_host(const std::string& host) {
  const std::string name = lower(bracketed(host));
  return name == "localhost" || name == "[::1]" || is_loopback_ipv4(name);
}

Guard::Guard(AccessOptions options) : options_(std::move(options)) {
  for (std::string& h : options_.hosts) h = lower(bracketed(h));
}

std::string Guard::cookie_name() const {
  return "icutter_token_" + std::to_string(options_.port);
}

bool Guard::host_allowed(const std::string& host_header) const {
  std::string name;
  int port = -1;
  if (!split_host(trim(host_header), name, port)) return false;
  // An allowed name may come with any port (a proxy in front forwards its own, or none).
  if (std::find(options_.hosts.begin(), options_.hosts.end(), name) != options_.hosts.end()) return true;
  if (options_.port != 0 && port != options_.port && !(port == -1 && options_.port == 80)) return false;
  return is_loopback_host(name);
}

bool Guard::origin_allowed(const std::string& origin) const {
  // http://, or https:// through a TLS proxy; never "null", file:// and the like.
  const std::string scheme = lower(origin.substr(0, origin.find("://") + 3));
  if (scheme != "http://" && scheme != "https://") return false;
  const std::string rest = origin.substr(scheme.size());
  if (rest.find('/') != std::string::npos) return false;
  std::string name;
  int port = -1;
  if (scheme == "https://" && (!split_host(rest, name, port) ||
                               std::find(options_.hosts.begin(), options_.hosts.end(), name) == options_.hosts.end()))
    return false;  // this server itself speaks plain HTTP: https is a proxy's name only
  return host_allowed(rest);
}

bool Guard::has_token(const Request& request) const {
  const std::string& auth = header(request, "authorization");
  if (lower(auth.substr(0, 7)) == "bearer " && same_secret(trim(auth.substr(7)), options_.token)) return true;
  const std::string& cookies = header(request, "cookie");
  const std::string want = cookie_name() + "=";
  for (std::size_t at = 0; at < cookies.size();) {
    const std::size_t end = std::min(cookies.find(';', at), cookies.size());
    const std::string item = trim(cookies.substr(at, end - at));
    if (item.rfind(want, 0) == 0 && same_secret(item.substr(want.size()), options_.token)) return true;
    at = end + 1;
  }
  const bool page = request.path == "/" || request.path == "/index.html";
  const auto query = request.query.find("token");
  return page && request.method == "GET" && query != request.query.end() && same_secret(query->second, options_.token);
}

std::optional<Response> Guard::refuse(const Request& request) const {
  const std::string& host = header(request, "host");
  if (host.empty()) return error_response(403, "HostNotAllowed", "the request has no Host header");
  if (!host_allowed(host))
    return error_response(403, "HostNotAllowed",
                          "this server answers only to 127.0.0.1, localhost, [::1]" +
                              std::string(options_.hosts.empty() ? "" : " and the names given to --host/--allow-host") +
                              (options_.port ? " on port " + std::to_string(options_.port) : std::string()) +
                              ", not to Host \"" + host.substr(0, 100) + "\"");
  if (!options_.token.empty() && !has_token(request))
    return error_response(401, "Unauthorized",
                          "this server needs its token: open the address icutter serve printed (.../?token=...), "
                          "or send \"Authorization: Bearer TOKEN\"");
  const std::string transfer = lower(trim(header(request, "transfer-encoding")));
  if (!transfer.empty() && transfer != "chunked")
    return error_response(415, "UnsupportedMediaType",
                          "only chunked transfer coding is accepted, not \"" + transfer.substr(0, 40) + "\"");
  // Another site's page may link to the page (a navigation), but neither read nor write the API.
  const bool api = request.path.rfind("/api/", 0) == 0;
  const bool safe = request.method == "GET" || request.method == "HEAD";
  const std::string site = lower(header(request, "sec-fetch-site"));
  if ((api || !safe) && !site.empty() && site != "same-origin" && site != "none")
    return error_response(
        403, "CrossSiteRequest",
        "a page of another site (Sec-Fetch-Site: " + site.substr(0, 40) + ") cannot use this session");
  if (safe) return std::nullopt;
  if (request.headers.count("origin") && !origin_allowed(header(request, "origin")))
    return error_response(
        403, "CrossSiteRequest",
        "a page of another origin (" + header(request, "origin").substr(0, 100) + ") cannot change this session");
  const std::string encoding = lower(trim(header(request, "content-encoding")));
  if (!encoding.empty() && encoding != "identity")
    return error_response(
        415, "UnsupportedMediaType",
        "compressed request bodies (Content-Encoding: " + encoding.substr(0, 40) + ") are not accepted");
  const std::string type = media_type(header(request, "content-type"));
  const bool upload = request.path == "/api/open";
  const char* wanted = upload ? "application/octet-stream" : "application/json";
  if (request.path.rfind("/api/", 0) == 0 && type != wanted)
    return error_response(415, "UnsupportedMediaType",
                          request.method + " " + request.path + " needs \"Content-Type: " + wanted + "\"" +
                              (type.empty() ? std::string() : ", not \"" + type.substr(0, 60) + "\""));
  return std::nullopt;
}

std::vector<std::pair<std::string, std::string>> Guard::answer_headers(const Request& request) const {
  if (options_.token.empty() || request.method != "GET") return {};
  const auto query = request.query.find("token");
  if (query == request.query.end() || !same_secret(query->second, options_.token)) return {};
  return {{"Set-Cookie", cookie_name() + "=" + options_.token + "; Path=/; HttpOnly; SameSite=Strict"}};
}

}  // namespace icutter::serve
