#include "http_request.h"

#include <cctype>
#include <string>

namespace icutter::serve {

namespace {

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
}

std::string url_decode(std::string_view s, bool plus_is_space) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && hex_digit(s[i + 1]) >= 0 && hex_digit(s[i + 2]) >= 0) {
      out += static_cast<char>(hex_digit(s[i + 1]) * 16 + hex_digit(s[i + 2]));
      i += 2;
    } else {
      out += plus_is_space && s[i] == '+' ? ' ' : s[i];
    }
  }
  return out;
}

}  // namespace

void parse_target(std::string_view target, Request& request) {
  const std::size_t q = target.find('?');
  request.path = url_decode(target.substr(0, q), false);
  if (q == std::string_view::npos) return;
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const std::size_t amp = rest.find('&');
    const std::string_view item = rest.substr(0, amp);
    const std::size_t eq = item.find('=');
    if (!item.empty())
      request.query[url_decode(item.substr(0, eq), true)] =
          eq == std::string_view::npos ? "" : url_decode(item.substr(eq + 1), true);
    rest = amp == std::string_view::npos ? std::string_view() : rest.substr(amp + 1);
  }
}

void add_header(Request& request, std::string_view name, std::string_view value) {
  std::string key(name);
  for (char& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::string& joined = request.headers[key];
  if (!joined.empty()) joined += key == "cookie" ? "; " : ", ";  // cookies are listed with ';'
  joined += value;
}

}  // namespace icutter::serve
