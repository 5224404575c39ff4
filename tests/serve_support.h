// What the server tests share: a small demo shape, its cuts as request bodies, and
// requests as the page sends them.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "icutter/cutfile.h"
#include "icutter/demo.h"
#include "server.h"

namespace icutter::serve::test_support {

constexpr int kResolution = 40;  // a small demo shape (about 650 vertices a 10 cells)

inline const DemoShape& demo() {
  static const DemoShape shape = demo_shape(kResolution);
  return shape;
}

// Cut c of the demo's cut file, as the body of POST /api/cut.
inline nlohmann::json demo_cut(int c) {
  return cut_file_json(CutFile{{demo().cuts.cuts.at(c)}})["cuts"][0];
}

// A request as the page sends it: Host this server, JSON (or a mesh upload's) content type.
inline Request request(const std::string& method, const std::string& path, std::string body = "",
                       std::map<std::string, std::string> query = {}) {
  Request r{method, path, std::move(query), {{"host", "127.0.0.1:8080"}}, std::move(body)};
  if (method == "POST")
    r.headers["content-type"] = path == "/api/open" ? "application/octet-stream" : "application/json";
  return r;
}

}  // namespace icutter::serve::test_support
