// icutter: cut semantic parts out of triangle meshes with rough strokes.
// Exit status: 0 success, 1 bad input or the cut cannot be made, 2 usage error.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>

#include "bench.h"
#include "commands.h"
#include "eval_command.h"
#include "icutter/status.h"
#include "serve.h"

int main(int argc, char** argv) {
  using namespace icutter::cli;
  CLI::App app{
      "iCutter: cut semantic parts out of 3D triangle meshes with one rough stroke along the wanted cut.\n"
      "Strokes come in a cut file (JSON: a camera and pixel strokes, see FORMATS.md)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "icutter 0.1.0");

  CutCommand cut;
  std::string weld = "auto";
  CLI::App* cut_app = app.add_subcommand("cut", "Cut a mesh with the strokes of a cut file; write labels, JSON, parts");
  cut_app->add_option("mesh", cut.mesh, "Mesh file: .obj, .off, .ply or .stl")->required();
  cut_app->add_option("--strokes", cut.strokes, "Cut file (JSON) with the camera and strokes of one or more cuts")
      ->required();
  cut_app->add_option("--labels", cut.labels, "Write per-face labels here (.seg: one integer a line, input order)");
  cut_app->add_option("--json", cut.json, "Write the result JSON here (pairs, isolines, cut polylines, timings)");
  cut_app->add_option("--parts", cut.parts, "Write each part as its own mesh into this folder (part_<label>.<fmt>)");
  cut_app->add_option("--parts-format", cut.parts_format, "Format of the part meshes")
      ->check(CLI::IsMember({"obj", "ply"}));
  cut_app->add_flag("--cap", cut.cap, "Close the holes a cut leaves in each part (for 3D printing)");
  cut_app
      ->add_option("--method", cut.method, "Field: icutter (fast, default), icutter-per-pair (the paper's way), naive")
      ->check(CLI::IsMember({"icutter", "icutter-per-pair", "naive"}));
  cut_app->add_option("--weld", weld, "Weld exactly coincident vertices: auto (triangle soups), on, off")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  cut_app->add_flag("-q,--quiet", cut.quiet, "Print nothing but errors");
  std::uint64_t max_file_mb = cut.load.max_file_bytes >> 20;
  cut_app->add_option("--max-file-mb", max_file_mb, "Refuse mesh files larger than this")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();

  DemoCommand demo;
  CLI::App* demo_app =
      app.add_subcommand("demo", "Make the built-in demo creature and its cut file, then cut it into parts");
  demo_app->add_option("--out", demo.out, "Folder for demo.obj, demo_cuts.json, labels, result JSON and parts")
      ->capture_default_str();
  demo_app->add_option("--resolution", demo.resolution, "Grid cells along the longest side")
      ->check(CLI::Range(24, 400))
      ->capture_default_str();
  demo_app->add_flag("-q,--quiet", demo.quiet, "Print nothing but errors");

  icutter::bench::BenchOptions bench;
  if (const char* data = std::getenv("ICUTTER_DATA")) bench.data_dir = data;
  if (bench.data_dir.empty() && std::filesystem::exists("../shared/data")) bench.data_dir = "../shared/data";
  CLI::App* bench_app = app.add_subcommand(
      "bench", "Time load, precompute and strokes per mesh size (7k-1M vertices) against the paper's per-pair way");
  bench_app->add_option("--data", bench.data_dir,
                        "Data folder (default $ICUTTER_DATA, else ../shared/data if present)");
  bench_app->add_option("--sizes", bench.sizes, "Mesh sizes to run")
      ->delimiter(',')
      ->check(CLI::IsMember({"7k", "50k", "250k", "1M"}))
      ->capture_default_str();
  bench_app->add_option("--repeats", bench.repeats, "Runs of each stroke")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  bench_app
      ->add_option("--baseline-pairs", bench.baseline_pairs,
                   "Pairs timed per stroke with the per-pair method over 60k vertices")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  bench_app->add_option("--json", bench.json, "Also write every number to this JSON file");
  bench_app->add_option("--work", bench.work_dir, "Folder for the generated meshes (default: a temp folder)");
  bench_app->add_option("--child", bench.child, "Internal: measure one size, print one JSON line")->group("");

  ServeCommand serve;
  CLI::App* serve_app = app.add_subcommand(
      "serve", "Serve the interactive web UI on a mesh (no MESH: the built-in demo shape); open the address it prints");
  serve_app->add_option("mesh", serve.mesh, "Mesh file: .obj, .off, .ply or .stl (default: the demo shape)");
  serve_app
      ->add_option("--host", serve.host,
                   "Address to listen on (loopback by default; any other needs the token the server prints)")
      ->capture_default_str();
  serve_app->add_option("--allow-host", serve.allow_hosts,
                        "Another name this server may be reached by (the Host header), e.g. a proxy's; repeatable");
  serve_app->add_option("--token", serve.token,
                        "Require this token, 16 characters or more (also $ICUTTER_TOKEN, which other users cannot "
                        "see in the process list; default: a random one beyond loopback, none on loopback)");
  serve_app->add_flag("--no-token", serve.no_token, "Require no token (refused unless --host is loopback)");
  serve_app->add_option("--port", serve.port, "Port (0: any free port)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  serve_app->add_option("--state-dir", serve.state_dir,
                        "Folder for autosaves and uploads (default $ICUTTER_STATE_DIR, $XDG_STATE_HOME/icutter or "
                        "~/.local/state/icutter)");
  serve_app->add_flag("--no-autosave", serve.no_autosave, "Keep the session in memory only");
  serve_app->add_option("--max-upload-mb", serve.max_upload_mb, "Largest mesh upload accepted")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();

  EvalCommand eval;
  CLI::App* eval_app = add_eval_subcommand(app, eval);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  cut.load.max_file_bytes = max_file_mb << 20;
  cut.load.weld = weld == "on"    ? icutter::WeldMode::On
                  : weld == "off" ? icutter::WeldMode::Off
                                  : icutter::WeldMode::Auto;
  try {
    if (*cut_app) return run_cut(cut);
    if (*demo_app) return run_demo(demo);
    if (*eval_app) return run_eval_command(eval);
    if (*serve_app) {
      serve.load.weld = cut.load.weld;
      return run_serve(serve);
    }
    if (*bench_app) return icutter::bench::run_bench(bench);
  } catch (const FileError& e) {
    fmt::print(stderr, "error: {} ({})\n", e.what, e.file);
    return 1;
  } catch (const icutter::Error& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 1;
  }
  return 2;
}
