// `icutter serve [MESH] [--host 127.0.0.1] [--port 8080]`: the web UI on one mesh.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "icutter/io.h"

namespace icutter::cli {

struct ServeCommand {
  std::string mesh;  // empty: the built-in demo shape
  std::string host = "127.0.0.1";
  int port = 8080;
  std::vector<std::string> allow_hosts;  // more names accepted in Host and Origin
  std::string token;                     // empty: a random one beyond loopback, none on it
  bool no_token = false;                 // only with a loopback host
  std::string state_dir;                 // empty: $ICUTTER_STATE_DIR, $XDG_STATE_HOME/icutter or ~/.local/state/icutter
  bool no_autosave = false;
  std::uint64_t max_upload_mb = 512;
  LoadOptions load;
};

// Opens the mesh, precomputes, then serves until SIGINT or SIGTERM. Returns 1 when it
// cannot bind, 2 for --no-token beyond loopback.
int run_serve(const ServeCommand& command);

}  // namespace icutter::cli
