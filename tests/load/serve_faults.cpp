// `icutter serve` under load and under SIGKILL, from outside, over loopback.
//
//   serve_faults load ICUTTER [SECONDS=20] [CLIENTS=8]
//     Starts `icutter serve` on the demo shape, then CLIENTS threads send requests for
//     SECONDS: cuts along the demo's junctions (POST /api/cut), state reads, and one request
//     in ten malformed (bad JSON, a stroke off the mesh, a wrong key), which must get a 4xx.
//     Prints throughput, latency percentiles and errors; fails on any 5xx, any failed
//     connection, a wrong status, or a server that is not alive afterwards.
//
//   serve_faults kill ICUTTER [KILLS=20]
//     Starts `icutter serve` on the demo with a state folder, makes it autosave over and
//     over (cut, accept, ..., clear), and SIGKILLs it at a random moment, KILLS times. After
//     each kill the autosave on disk must be a whole cut file with the cuts of the last
//     answered request or of the one in flight (the old or the new session, never a broken
//     one), and a restarted server must resume exactly it. Counts the kills that landed
//     during a write (a temporary file left beside the autosave).
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "icutter/cutfile.h"
#include "icutter/demo.h"
#include "icutter/status.h"
#include "server.h"
#include "support/http_client.h"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

int failures = 0;
void check(bool ok, const std::string& what) {
  if (!ok) {
    ++failures;
    std::cerr << "FAILED: " << what << "\n";
  }
}

// A running `icutter serve`, started with fork/exec; its stdout gives the port.
struct ServerProcess {
  pid_t pid = -1;
  int port = 0;
  std::string output;

  ServerProcess(const std::string& binary, const std::string& state_dir) {
    int pipe_fds[2];
    if (::pipe(pipe_fds) != 0) throw std::runtime_error("pipe failed");
    pid = ::fork();
    if (pid == 0) {
      ::dup2(pipe_fds[1], 1);
      ::close(pipe_fds[0]);
      std::vector<std::string> args = {binary, "serve", "--port", "0"};
      if (state_dir.empty()) {
        args.push_back("--no-autosave");
      } else {
        args.push_back("--state-dir");
        args.push_back(state_dir);
      }
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(binary.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(pipe_fds[1]);
    // Read until the line with the address (the demo precomputes first: give it time).
    const auto deadline = Clock::now() + std::chrono::seconds(120);
    char buffer[512];
    while (port == 0 && Clock::now() < deadline) {
      const ssize_t n = ::read(pipe_fds[0], buffer, sizeof buffer);
      if (n <= 0) break;
      output.append(buffer, static_cast<std::size_t>(n));
      const std::size_t at = output.find("http://127.0.0.1:");
      if (at != std::string::npos && output.find('/', at + 17) != std::string::npos)
        port = std::atoi(output.c_str() + at + 17);
    }
    // Keep draining its output so that it never blocks on a full pipe.
    std::thread([fd = pipe_fds[0]] {
      char sink[512];
      while (::read(fd, sink, sizeof sink) > 0) {
      }
      ::close(fd);
    }).detach();
    if (port == 0) throw std::runtime_error("icutter serve did not print its address: " + output);
  }
  bool alive() const { return ::waitpid(pid, nullptr, WNOHANG) == 0; }
  void kill_now() {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    pid = -1;
  }
  void stop() {
    if (pid < 0) return;
    ::kill(pid, SIGTERM);
    for (int i = 0; i < 100 && alive(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (alive()) ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    pid = -1;
  }
  ~ServerProcess() { stop(); }
};

// The demo's cuts as POST /api/cut bodies (the server builds the same demo shape).
std::vector<std::string> demo_cut_bodies() {
  const icutter::DemoShape demo = icutter::demo_shape(icutter::serve::ServeOptions{}.demo_resolution);
  const json file = icutter::cut_file_json(demo.cuts);
  std::vector<std::string> bodies;
  for (const json& cut : file["cuts"]) bodies.push_back(cut.dump());
  return bodies;
}

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  return values[std::min(values.size() - 1, static_cast<std::size_t>(p / 100 * values.size()))];
}

int run_load(const std::string& binary, double seconds, int clients) {
  const std::vector<std::string> cuts = demo_cut_bodies();
  ServerProcess server(binary, "");
  std::cout << "load: icutter serve on port " << server.port << ", " << clients << " clients for " << seconds << " s\n";
  const json off_mesh = [&] {
    json cut = json::parse(cuts[0]);
    for (json& stroke : cut["strokes"])
      for (json& p : stroke) p = {1, 1};
    return cut;
  }();
  // Malformed requests and the statuses they must get.
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"{ not json", "4"}, {off_mesh.dump(), "4"}, {R"({"camera": 3, "strokes": []})", "4"}, {"[]", "4"}};
  std::mutex mutex;
  std::vector<double> cut_ms, state_ms, bad_ms;
  std::atomic<long> ok{0}, client_errors{0}, server_errors{0}, connection_errors{0}, wrong{0};
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c) {
    threads.emplace_back([&, c] {
      icutter::test::HttpClient client(server.port);
      std::mt19937 rng(c);
      std::vector<double> my_cut, my_state, my_bad;
      while (Clock::now() < end) {
        const int kind = rng() % 10;  // 0: malformed, 1-2: state, else a cut
        const auto start = Clock::now();
        std::string expect = "2";
        std::optional<icutter::test::HttpAnswer> result = [&] {
          if (kind == 0) {
            const auto& [body, status] = bad[rng() % bad.size()];
            expect = status;
            return client.post("/api/cut", body, "application/json");
          }
          if (kind <= 2) return client.get("/api/state");
          return client.post("/api/cut", cuts[rng() % cuts.size()], "application/json");
        }();
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
        if (!result) {
          ++connection_errors;
          continue;
        }
        const int status = result->status;
        if (status >= 500) ++server_errors;
        if (std::to_string(status)[0] != expect[0]) {
          ++wrong;
          if (wrong < 5) std::cerr << "unexpected " << status << ": " << result->body.substr(0, 200) << "\n";
        }
        if (status < 400) ++ok;
        if (status >= 400 && status < 500) ++client_errors;
        (kind == 0 ? my_bad : kind <= 2 ? my_state : my_cut).push_back(ms);
      }
      std::lock_guard lock(mutex);
      cut_ms.insert(cut_ms.end(), my_cut.begin(), my_cut.end());
      state_ms.insert(state_ms.end(), my_state.begin(), my_state.end());
      bad_ms.insert(bad_ms.end(), my_bad.begin(), my_bad.end());
    });
  }
  for (std::thread& t : threads) t.join();
  const long total = static_cast<long>(cut_ms.size() + state_ms.size() + bad_ms.size());
  std::printf("load: %ld requests in %.0f s = %.1f requests/s (%zu cuts, %zu state reads, %zu malformed)\n", total,
              seconds, total / seconds, cut_ms.size(), state_ms.size(), bad_ms.size());
  for (const auto& [name, values] : std::vector<std::pair<const char*, const std::vector<double>*>>{
           {"cut", &cut_ms}, {"state", &state_ms}, {"malformed", &bad_ms}})
    std::printf("load: %-9s latency ms: p50 %.1f  p90 %.1f  p99 %.1f  max %.1f\n", name, percentile(*values, 50),
                percentile(*values, 90), percentile(*values, 99), percentile(*values, 100));
  std::printf("load: %ld ok, %ld 4xx (all expected: %s), %ld 5xx, %ld failed connections, %ld wrong statuses\n",
              ok.load(), client_errors.load(), wrong == 0 ? "yes" : "no", server_errors.load(),
              connection_errors.load(), wrong.load());
  check(server_errors == 0, "no 5xx");
  check(connection_errors == 0, "no failed connection");
  check(wrong == 0, "every request got the status it should");
  check(cut_ms.size() > 10, "cuts were answered");
  check(server.alive(), "the server is alive after the load");
  icutter::test::HttpClient after(server.port);
  const auto state = after.get("/api/state");
  check(state && state->status == 200, "the server still answers");
  return failures == 0 ? 0 : 1;
}

// The number of cuts in an autosave, or nullopt when it is not a whole, valid cut file.
std::optional<int> autosave_cuts(const fs::path& path, std::string* why) {
  try {
    std::ifstream in(path);
    const json j = json::parse(in);
    const icutter::CutFile file = icutter::parse_cut_file(j);
    return j.contains("cuts") ? static_cast<int>(file.cuts.size()) : 0;
  } catch (const std::exception& e) {
    *why = e.what();
    return std::nullopt;
  }
}

int run_kill(const std::string& binary, int kills) {
  const std::vector<std::string> cuts = demo_cut_bodies();
  const fs::path state_dir = fs::temp_directory_path() / ("icutter_kill_test_" + std::to_string(::getpid()));
  fs::remove_all(state_dir);
  fs::create_directories(state_dir);
  std::mt19937 rng(42);
  int mid_write = 0, old_kept = 0, new_kept = 0;
  int acked = 0;  // cuts in the session after the last answered request
  for (int k = 0; k < kills; ++k) {
    ServerProcess server(binary, state_dir.string());
    icutter::test::HttpClient client(server.port);
    // The restarted server resumed what is on disk.
    const auto state = client.get("/api/state");
    check(state && state->status == 200, "state after restart");
    if (!state) break;
    const int resumed = static_cast<int>(json::parse(state->body)["state"]["parts"].size()) - 1;
    check(resumed == acked, "kill " + std::to_string(k) + ": the restarted server resumed " + std::to_string(resumed) +
                                " cuts, the disk had " + std::to_string(acked));
    acked = resumed;
    // Autosave over and over in a thread (a cut accepted, then the new part renamed ten
    // times with a 200-character name, ...; clear after the last cut); kill the server at a
    // random moment.
    std::atomic<int> in_flight{acked}, answered{acked};
    std::atomic<int> in_flight_rename{-1}, answered_rename{-1};  // rename i names the last part "rename-i-..."
    std::atomic<bool> stop{false};
    std::thread worker([&] {
      icutter::test::HttpClient c(server.port);
      int n = answered, renames = 0;
      while (!stop) {
        if (n >= 1 && renames < 10) {
          const int i = renames + 100 * k;
          in_flight_rename = i;
          const json body = {{"label", n}, {"name", "rename-" + std::to_string(i) + "-" + std::string(180, 'x')}};
          if (auto r = c.post("/api/part", body.dump(), "application/json"); r && r->status == 200) {
            answered_rename = i;
            ++renames;
          }
          continue;
        }
        if (n >= static_cast<int>(cuts.size())) {
          in_flight = 0;
          if (auto r = c.post("/api/clear", "{}", "application/json"); r && r->status == 200) {
            answered = n = 0;
            answered_rename = in_flight_rename = -1;
          }
          continue;
        }
        if (auto r = c.post("/api/cut", cuts[n], "application/json"); !r || r->status != 200) {
          if (r) check(false, "cut: " + std::to_string(r->status) + " " + r->body.substr(0, 300));
          continue;
        }
        in_flight = n + 1;
        auto r = c.post("/api/accept", "{}", "application/json");
        if (!r) continue;
        if (r->status == 200) {
          answered = n = n + 1;
          answered_rename = in_flight_rename = -1;
          renames = 0;
        }
      }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(200 + rng() % 1500));
    server.kill_now();
    stop = true;
    worker.join();
    // What is on disk.
    fs::path autosave;
    bool temp_left = false;
    for (const auto& entry : fs::directory_iterator(state_dir)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind('.', 0) == 0 && name.find(".tmp.") != std::string::npos) {
        temp_left = true;
        fs::remove(entry.path());
      } else if (entry.path().extension() == ".json") {
        autosave = entry.path();
      }
    }
    mid_write += temp_left;
    std::string why;
    const std::optional<int> on_disk = autosave.empty() ? std::optional<int>(0) : autosave_cuts(autosave, &why);
    check(on_disk.has_value(), "kill " + std::to_string(k) + ": the autosave is broken: " + why);
    if (!on_disk) break;
    const int old_count = answered, new_count = in_flight;
    check(*on_disk == old_count || *on_disk == new_count,
          "kill " + std::to_string(k) + ": the autosave has " + std::to_string(*on_disk) + " cuts; the old session " +
              std::to_string(old_count) + ", the new " + std::to_string(new_count));
    if (*on_disk == old_count && old_count >= 1) {  // the last part's name: the old or the new rename
      std::ifstream in(autosave);
      const std::string name = json::parse(in)["cuts"].back().value("name", "");
      const int i = name.rfind("rename-", 0) == 0 ? std::atoi(name.c_str() + 7) : -1;
      check(i == answered_rename || i == in_flight_rename,
            "kill " + std::to_string(k) + ": the autosave names the part after rename " + std::to_string(i) +
                "; the old session " + std::to_string(answered_rename) + ", the new " +
                std::to_string(in_flight_rename));
      (i == answered_rename ? old_kept : new_kept)++;
    } else {
      (*on_disk == old_count ? old_kept : new_kept)++;
    }
    acked = *on_disk;
  }
  std::printf(
      "kill: %d SIGKILLs during autosaves: the autosave was whole every time (%d the last answered session, "
      "%d the one in flight), %d kills landed inside a write (a temporary file left), every restart resumed "
      "the file on disk\n",
      kills, old_kept, new_kept, mid_write);
  fs::remove_all(state_dir);
  return failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  ::signal(SIGPIPE, SIG_IGN);
  if (argc < 3) {
    std::cerr << "usage: serve_faults load ICUTTER [SECONDS [CLIENTS]] | kill ICUTTER [KILLS]\n";
    return 2;
  }
  const std::string mode = argv[1], binary = argv[2];
  try {
    if (mode == "load") return run_load(binary, argc > 3 ? std::atof(argv[3]) : 20, argc > 4 ? std::atoi(argv[4]) : 8);
    if (mode == "kill") return run_kill(binary, argc > 3 ? std::atoi(argv[3]) : 20);
  } catch (const std::exception& e) {
    std::cerr << "FAILED: " << e.what() << "\n";
    return 1;
  }
  std::cerr << "unknown mode " << mode << "\n";
  return 2;
}
