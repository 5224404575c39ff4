// Who may ask `icutter serve` what. A local server is attacked through the user's own
// browser: a page on another site can send it requests (cross-site writes) and, by
// rebinding its DNS name to 127.0.0.1, read the answers. The guard answers before any
// route runs, from the request's headers alone (the body is not read when it refuses):
//   - Host must name this server: 127.0.0.1, localhost or [::1] with the server's port, or
//     an allowed name (--host, --allow-host) with any port, as a proxy in front sends it
//     (403 HostNotAllowed): a rebinding page sends its own name.
//   - With a token (required beyond loopback), every request carries it: the page's cookie
//     (set when the printed address ?token=... is opened; SameSite=Strict, so a link from
//     another site opens the page without it: 401), or "Authorization: Bearer T"
//     (401 Unauthorized).
//   - No page of another site may use the API, not even to read (Sec-Fetch-Site must be
//     same-origin, none or absent for /api/*; a link to the page itself is fine).
//   - A request that changes anything (any method but GET and HEAD) must come from this
//     origin: Sec-Fetch-Site same-origin, none or absent, Origin absent or this server's
//     (403 CrossSiteRequest); it must say what it sends with a type no form or simple
//     request can set: application/json, or application/octet-stream for a mesh upload
//     (415 UnsupportedMediaType); and it may not be compressed (415). No request may use
//     a transfer coding but chunked (415).
// No CORS header is ever sent, so other origins cannot read an answer either.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace icutter::serve {

struct Request;
struct Response;

struct AccessOptions {
  std::vector<std::string> hosts;  // names accepted in Host and Origin besides loopback
  int port = 0;                    // the port Host must carry; 0: any (no socket bound yet)
  std::string token;               // empty: none required
};

class Guard {
 public:
  explicit Guard(AccessOptions options);
  void set_port(int port) { options_.port = port; }

  // The refusal of `request` (its headers, method, path and query), or nothing.
  std::optional<Response> refuse(const Request& request) const;
  // Headers for the answer to an admitted request: the token's cookie when the page was
  // opened with ?token=.
  std::vector<std::pair<std::string, std::string>> answer_headers(const Request& request) const;
  // The cookie that carries the token (one per port: several servers on one machine).
  std::string cookie_name() const;

 private:
  bool host_allowed(const std::string& host_header) const;
  bool origin_allowed(const std::string& origin) const;
  bool has_token(const Request& request) const;

  AccessOptions options_;
};

// Whether `host` is a loopback name or address (127.0.0.0/8, ::1, localhost).
bool is_loopback_host(const std::string& host);

}  // namespace icutter::serve
