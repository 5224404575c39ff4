// An HTTP request head, as the socket front parsed it, made into a serve::Request: the
// target split into path and query (both percent-decoded, '+' a space in the query), and
// header names in lower case (repeated headers joined with ", ", cookies with "; ").
#pragma once

#include <string_view>

#include "server.h"

namespace icutter::serve {

void parse_target(std::string_view target, Request& request);
void add_header(Request& request, std::string_view name, std::string_view value);

}  // namespace icutter::serve
