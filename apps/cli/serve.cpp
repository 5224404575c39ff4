#include "serve.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <fmt/core.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <thread>

#include "commands.h"
#include "http.h"
#include "icutter/progress.h"
#include "icutter/status.h"
#include "server.h"

namespace icutter::cli {

namespace {

std::string default_state_dir() {
  if (const char* dir = std::getenv("ICUTTER_STATE_DIR"); dir && *dir) return dir;
  if (const char* dir = std::getenv("XDG_STATE_HOME"); dir && *dir) return std::string(dir) + "/icutter";
  if (const char* home = std::getenv("HOME"); home && *home) return std::string(home) + "/.local/state/icutter";
  return "";
}

// The names a wildcard address (0.0.0.0, ::) is reached by: the machine's name and the
// addresses of its interfaces.
std::vector<std::string> own_names() {
  std::vector<std::string> names;
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) == 0 && host[0]) names.push_back(host);
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return names;
  for (ifaddrs* a = list; a; a = a->ifa_next) {
    if (!a->ifa_addr || (a->ifa_addr->sa_family != AF_INET && a->ifa_addr->sa_family != AF_INET6)) continue;
    char text[INET6_ADDRSTRLEN] = {};
    const void* address = a->ifa_addr->sa_family == AF_INET
                              ? static_cast<const void*>(&reinterpret_cast<sockaddr_in*>(a->ifa_addr)->sin_addr)
                              : static_cast<const void*>(&reinterpret_cast<sockaddr_in6*>(a->ifa_addr)->sin6_addr);
    if (::inet_ntop(a->ifa_addr->sa_family, address, text, sizeof text)) names.push_back(text);
  }
  ::freeifaddrs(list);
  return names;
}

int signal_pipe[2] = {-1, -1};

void on_signal(int signal) {
  const char byte = static_cast<char>(signal);
  (void)!::write(signal_pipe[1], &byte, 1);  // async-signal-safe
}

std::string random_token() {
  std::random_device device;
  std::string token;
  for (int i = 0; i < 4; ++i) token += fmt::format("{:08x}", device());
  return token;
}

}  // namespace

int run_serve(const ServeCommand& command) {
  const bool loopback = serve::is_loopback_host(command.host);
  const bool wildcard = command.host == "0.0.0.0" || command.host == "::" || command.host == "[::]";
  if (command.no_token && !loopback) {
    fmt::print(stderr, "error: --no-token is only allowed with a loopback --host (127.0.0.1, localhost, ::1)\n");
    return 2;
  }
  // SIGINT and SIGTERM write their number into a pipe (the handler may run on any thread,
  // a library's too) that a thread of ours reads: before the server listens the process
  // ends at once (nothing is open to save); then the server stops and run_serve returns 0.
  // Every change was autosaved when it was answered, so stopping loses nothing.
  if (::pipe2(signal_pipe, O_CLOEXEC) != 0) throw FileError{"cannot make a pipe for signals", "serve"};
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
  std::atomic<serve::HttpServer*> listening{nullptr};
  std::atomic<bool> done{false};
  // A second signal while the server winds down (a cut still computing) ends it at once.
  std::thread waiter([&] {
    for (int seen = 0;; ++seen) {
      char signal = 0;
      while (::read(signal_pipe[0], &signal, 1) < 0 && errno == EINTR) {
      }
      if (done) return;
      serve::HttpServer* http = listening.load();
      if (!http || seen > 0) std::_Exit(128 + signal);
      http->stop();
    }
  });
  struct Join {
    std::thread& waiter;
    std::atomic<bool>& done;
    ~Join() {  // wakes the waiter when no signal came
      done = true;
      const char none = 0;
      (void)!::write(signal_pipe[1], &none, 1);
      waiter.join();
    }
  } join{waiter, done};

  serve::ServeOptions options;
  options.state_dir = command.no_autosave ? "" : command.state_dir.empty() ? default_state_dir() : command.state_dir;
  options.limits.max_upload_bytes = command.max_upload_mb << 20;
  options.load = command.load;
  options.progress = terminal_progress(stderr, "serve", 1000);
  options.access.hosts = command.allow_hosts;
  if (wildcard) {
    for (std::string& name : own_names()) options.access.hosts.push_back(std::move(name));
  } else if (!loopback) {
    options.access.hosts.push_back(command.host);
  }
  std::string token = command.token;
  if (const char* from_env = std::getenv("ICUTTER_TOKEN"); token.empty() && from_env) token = from_env;
  if (!token.empty() && token.size() < 16) {
    fmt::print(stderr, "error: the token must have at least 16 characters (a random one is printed without --token)\n");
    return 2;
  }
  options.access.token = token.empty() && !loopback && !command.no_token ? random_token() : token;
  if (!loopback)
    fmt::print(stderr,
               "serve: warning: listening on {} lets other machines on the network reach this server; every "
               "request needs the token in the address below (or \"Authorization: Bearer TOKEN\")\n",
               command.host);
  serve::Server server(options);
  std::string summary;
  try {
    summary = command.mesh.empty() ? server.open_demo() : server.open_path(command.mesh);
  } catch (const Error& e) {
    throw FileError{std::string("cannot open the mesh: ") + e.what(), command.mesh.empty() ? "demo" : command.mesh};
  }
  fmt::print("serve: {}\n", summary);
  if (!options.state_dir.empty()) fmt::print("serve: autosaving into {}\n", options.state_dir);

  serve::HttpServer http(server);
  const int port = http.bind(command.host, command.port);
  if (port < 0) throw FileError{"cannot listen on port " + std::to_string(command.port), command.host};
  std::string shown = command.host.find(':') != std::string::npos && command.host.front() != '['
                          ? "[" + command.host + "]"
                          : command.host;
  if (wildcard) shown = options.access.hosts.empty() ? "127.0.0.1" : options.access.hosts.front();
  const std::string query = options.access.token.empty() ? "" : "?token=" + options.access.token;
  fmt::print("serve: open http://{}:{}/{} in a browser (Ctrl+C stops)\n", shown, port, query);
  std::fflush(stdout);
  listening = &http;
  http.listen();
  listening = nullptr;
  return 0;
}

}  // namespace icutter::cli
