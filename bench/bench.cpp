// `icutter bench`: every size runs in a child process (`icutter bench --child SIZE`) that
// prints one JSON line, so that peak memory is per mesh; the parent prints the tables.
//
// Sizes (with the data folder; without it, the built-in demo creature stands in):
//   7k    the cow, PSB 381 (6,938 vertices, the paper's "Cow"), strokes simulated along its
//         human segmentation's part boundaries   | demo creature at resolution 40
//   50k   Feline, models/feline_49864v.obj, four strokes drawn by hand (leg, wing, tail, neck)
//                                                 | demo creature at resolution 108
//   250k  the 50k mesh, midpoint-subdivided once (4x triangles), same strokes
//   1M    the 50k mesh with every edge cut in 5 (25x triangles: 1.25M vertices for Feline)
// Generated meshes are written as OBJ and loaded back, so "load" is what a user waits for.
#include "bench.h"

#include <fmt/core.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <thread>

#include "icutter/cutfile.h"
#include "icutter/demo.h"
#include "icutter/io.h"
#include "icutter/laplacian.h"
#include "icutter/progress.h"
#include "icutter/session.h"
#include "icutter/shapes.h"
#include "icutter/simulate.h"
#include "icutter/status.h"

namespace icutter::bench {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// Median, min and max of a sample.
json stats(std::vector<double> x) {
  if (x.empty()) return {{"median", nullptr}, {"min", nullptr}, {"max", nullptr}, {"n", 0}};
  std::sort(x.begin(), x.end());
  const std::size_t n = x.size();
  const double median = n % 2 ? x[n / 2] : (x[n / 2 - 1] + x[n / 2]) / 2;
  return {{"median", median}, {"min", x.front()}, {"max", x.back()}, {"n", n}};
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // KiB on Linux
}

// Strokes on Feline seen from the front (+z), 800 x 800 pixels: the raised front leg, the
// near wing's root, the tail's root, the neck. They also fit the subdivided Felines.
constexpr const char* kFelineStrokes = R"({"version": 1, "cuts": [
 {"camera": {"width": 800, "height": 800, "eye": [0, 0, 3.2], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40},
  "strokes": [[[600, 450], [592, 470], [584, 490], [575, 510], [566, 530], [556, 550], [548, 568]]]},
 {"camera": {"width": 800, "height": 800, "eye": [0, 0, 3.2], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40},
  "strokes": [[[400, 300], [430, 350], [470, 390], [510, 420], [540, 430]]]},
 {"camera": {"width": 800, "height": 800, "eye": [0, 0, 3.2], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40},
  "strokes": [[[152, 392], [144, 405], [138, 420], [134, 435], [132, 448]]]},
 {"camera": {"width": 800, "height": 800, "eye": [0, 0, 3.2], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40},
  "strokes": [[[545, 255], [565, 285], [585, 310], [605, 330], [625, 345]]]}
]})";

struct BenchMesh {
  std::string name;  // what the table shows
  std::string file;  // what is loaded
  std::string seg;   // ground truth to simulate strokes from, if any
  std::optional<CutFile> strokes;
  double make_ms = 0;  // generating and writing the mesh (not part of load)
};

std::string write_generated(const Mesh& mesh, const std::string& work_dir, const std::string& name) {
  fs::create_directories(work_dir);
  const std::string path = (fs::path(work_dir) / (name + ".obj")).string();
  write_obj(path, mesh.V, mesh.F);
  return path;
}

// The 50k mesh and its strokes: Feline, or the demo creature at a similar size.
BenchMesh base_50k(const std::string& data_dir, Mesh& mesh) {
  BenchMesh m;
  const fs::path feline = fs::path(data_dir) / "models" / "feline_49864v.obj";
  if (!data_dir.empty() && fs::exists(feline)) {
    m.name = "Feline";
    m.file = feline.string();
    mesh = load_mesh(m.file);
    m.strokes = parse_cut_file(json::parse(kFelineStrokes));
  } else {
    DemoShape demo = demo_shape(108);
    m.name = "demo creature";
    mesh = std::move(demo.mesh);
    m.strokes = std::move(demo.cuts);
  }
  return m;
}

BenchMesh make_mesh(const std::string& size, const std::string& data_dir, const std::string& work_dir) {
  const auto start = std::chrono::steady_clock::now();
  BenchMesh m;
  if (size == "7k") {
    const fs::path off = fs::path(data_dir) / "psb" / "off" / "381.off";
    const fs::path seg = fs::path(data_dir) / "psb" / "seg" / "381" / "381_0.seg";
    if (!data_dir.empty() && fs::exists(off) && fs::exists(seg)) {
      m = {"Cow (PSB 381)", off.string(), seg.string(), std::nullopt, 0};
    } else {
      DemoShape demo = demo_shape(40);
      m = {"demo creature", write_generated(demo.mesh, work_dir, "bench_7k"), "", std::move(demo.cuts), 0};
    }
  } else if (size == "50k" || size == "250k" || size == "1M") {
    Mesh mesh;
    m = base_50k(data_dir, mesh);
    if (size == "250k") {
      m.name += " x4 (midpoint)";
      mesh = subdivide_midpoint(mesh);
    } else if (size == "1M") {
      m.name += " x25 (edges in 5)";
      mesh = subdivide_uniform(mesh, 5);
    }
    if (size != "50k" || m.file.empty()) m.file = write_generated(mesh, work_dir, "bench_" + size);
  } else {
    throw std::invalid_argument("unknown size '" + size + "' (7k, 50k, 250k, 1M)");
  }
  m.make_ms = ms_since(start);
  return m;
}

// Strokes along the boundaries of the ground truth's parts (one closed loop, 2-45% of the
// area), at most `count`.
CutFile simulated_strokes(const CutSession& session, const std::string& seg_path, int count) {
  const Mesh& mesh = session.mesh();
  const std::vector<int> seg = read_seg(seg_path);
  std::vector<int> labels(mesh.face_count());
  for (int t = 0; t < mesh.face_count(); ++t) labels[t] = seg.at(mesh.input_face[t]);
  const int label_count = *std::max_element(labels.begin(), labels.end()) + 1;
  double total_area = 0;
  for (double a : session.geometry().face_area) total_area += a;
  CutFile file;
  for (int label = 0; label < label_count && static_cast<int>(file.cuts.size()) < count; ++label) {
    std::vector<char> part(mesh.face_count(), 0);
    double area = 0;
    for (int t = 0; t < mesh.face_count(); ++t)
      if (labels[t] == label) part[t] = 1, area += session.geometry().face_area[t];
    if (area < 0.02 * total_area || area > 0.45 * total_area) continue;
    const auto loops = part_boundary_loops(mesh, session.geometry().topology, part);
    if (loops.size() != 1) continue;
    const auto stroke = simulate_stroke(mesh, session.raycaster(), loops[0]);
    if (!stroke) continue;
    CutSpec spec;
    spec.camera = stroke->camera;
    spec.strokes = {stroke->stroke};
    file.cuts.push_back(std::move(spec));
  }
  return file;
}

json measure(const BenchOptions& options, const std::string& size) {
  const std::string work_dir =
      options.work_dir.empty() ? (fs::temp_directory_path() / "icutter-bench").string() : options.work_dir;
  const bool huge = size == "1M";
  const int repeats = std::max(1, options.repeats);
  const int load_repeats = huge ? 1 : size == "250k" ? std::min(repeats, 2) : std::min(repeats, 3);
  BenchMesh bm = make_mesh(size, options.data_dir, work_dir);

  json out = {{"size", size}, {"name", bm.name}, {"make_ms", bm.make_ms}};
  std::vector<double> load;
  Mesh mesh;
  for (int r = 0; r < load_repeats; ++r) {
    const auto t = std::chrono::steady_clock::now();
    mesh = load_mesh(bm.file);
    load.push_back(ms_since(t));
  }
  out["vertices"] = mesh.vertex_count();
  out["triangles"] = mesh.face_count();
  out["load_ms"] = stats(load);

  std::vector<double> geometry, laplacian_ms, ordering, factor, raycast, total;
  std::unique_ptr<CutSession> session;
  for (int r = 0; r < load_repeats; ++r) {
    session.reset();
    SessionOptions session_options;
    session_options.progress = terminal_progress(stderr, "precompute", 1000);
    session = std::make_unique<CutSession>(mesh, session_options);
    const PrecomputeTimings& p = session->precompute_timings();
    geometry.push_back(p.geometry);
    laplacian_ms.push_back(p.laplacian);
    ordering.push_back(p.ordering);
    factor.push_back(p.factor);
    raycast.push_back(p.raycast);
    total.push_back(p.total);
  }
  out["precompute_ms"] = {{"geometry", stats(geometry)}, {"laplacian", stats(laplacian_ms)},
                          {"ordering", stats(ordering)}, {"factor", stats(factor)},
                          {"raycast", stats(raycast)},   {"total", stats(total)}};

  const CutFile strokes = bm.strokes ? *bm.strokes : simulated_strokes(*session, bm.seg, 4);
  std::vector<double> sampling, field, isolines, refine, stroke_total, ratios, baseline_total, pairs;
  json per_stroke = json::array();
  std::vector<CutResult> firsts;
  for (std::size_t c = 0; c < strokes.cuts.size(); ++c) {
    const CutRequest request = to_request(strokes.cuts[c]);
    std::vector<double> this_total;
    json entry = {{"stroke", c + 1}};
    try {
      for (int r = 0; r < repeats; ++r) {
        CutResult result = session->cut(request);
        sampling.push_back(result.timings.sampling);
        field.push_back(result.timings.field);
        isolines.push_back(result.timings.isolines);
        refine.push_back(result.timings.refine);
        stroke_total.push_back(result.timings.total);
        this_total.push_back(result.timings.total);
        if (r == 0) firsts.push_back(std::move(result));
      }
      entry["pairs"] = firsts.back().pairs.size();
      entry["total_ms"] = stats(this_total);
      pairs.push_back(static_cast<double>(firsts.back().pairs.size()));
    } catch (const Error& e) {
      entry["error"] = e.what();
      firsts.emplace_back();
    }
    per_stroke.push_back(entry);
  }
  out["peak_mb"] = peak_rss_mb();  // before the baseline, which needs factorizations of its own

  // The paper's way on the same strokes: one Dirichlet solve per pair.
  const bool extrapolate = mesh.vertex_count() > 60000;
  Eigen::SparseMatrix<double> L;
  if (extrapolate)
    L = laplacian(mesh.vertex_count(), session->geometry().topology.edges,
                  edge_weights(mesh, session->geometry(), session->options().weights));
  for (std::size_t c = 0; c < strokes.cuts.size(); ++c) {
    json& entry = per_stroke[c];
    if (entry.contains("error")) continue;
    const CutResult& fast = firsts[c];
    double baseline = 0;
    if (!extrapolate) {
      CutRequest request = to_request(strokes.cuts[c]);
      request.method = FieldMethod::PerPair;
      baseline = session->cut(request).timings.total;
    } else {
      const std::size_t k = std::min<std::size_t>(std::max(1, options.baseline_pairs), fast.pairs.size());
      const std::vector<VertexPair> some(fast.pairs.begin(), fast.pairs.begin() + k);
      const auto t = std::chrono::steady_clock::now();
      per_pair_field(L, some);
      const double field_ms = ms_since(t) / k * fast.pairs.size();
      baseline = fast.timings.sampling + field_ms + fast.timings.isolines + fast.timings.refine;
      entry["baseline_pairs_timed"] = k;
    }
    entry["per_pair_total_ms"] = baseline;
    const double fast_median = entry["total_ms"]["median"].get<double>();
    entry["ratio"] = baseline / fast_median;
    baseline_total.push_back(baseline);
    ratios.push_back(baseline / fast_median);
  }
  out["strokes"] = per_stroke;
  out["stroke_ms"] = {{"sampling", stats(sampling)},
                      {"field", stats(field)},
                      {"isolines", stats(isolines)},
                      {"refine", stats(refine)},
                      {"total", stats(stroke_total)}};
  out["pairs"] = stats(pairs);
  out["per_pair_total_ms"] = stats(baseline_total);
  out["ratio"] = stats(ratios);
  out["baseline_extrapolated"] = extrapolate;
  return out;
}

std::string cpu_name() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// "12.3" or "1,234" with a spread "[min-max]" when asked.
std::string ms(const json& s, bool spread = false) {
  if (s["median"].is_null()) return "-";
  const double m = s["median"].get<double>();
  std::string text = m >= 100  ? fmt::format("{:.0f}", m)
                     : m >= 10 ? fmt::format("{:.1f}", m)
                               : fmt::format("{:.2f}", m);
  if (spread) text += fmt::format(" [{:.1f}-{:.1f}]", s["min"].get<double>(), s["max"].get<double>());
  return text;
}

void print_tables(const std::vector<json>& results, const BenchOptions& options) {
  fmt::print("\n## Load and precompute, once per mesh (ms; median of runs)\n\n");
  fmt::print(
      "| mesh | vertices | triangles | load | geometry | laplacian | ordering | factor | raycast | precompute "
      "| load + precompute | peak MB |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const json& r : results) {
    if (r.contains("error")) continue;
    const json& p = r["precompute_ms"];
    fmt::print("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.0f} | {:.0f} |\n", r["name"].get<std::string>(),
               r["vertices"].get<int>(), r["triangles"].get<int>(), ms(r["load_ms"]), ms(p["geometry"]),
               ms(p["laplacian"]), ms(p["ordering"]), ms(p["factor"]), ms(p["raycast"]), ms(p["total"]),
               r["load_ms"]["median"].get<double>() + p["total"]["median"].get<double>(), r["peak_mb"].get<double>());
  }
  fmt::print("\n## One stroke: stroke in, labels out (ms; median [min-max] over strokes x {} runs)\n\n",
             options.repeats);
  fmt::print(
      "| mesh | strokes | pairs | sampling | field | isolines | refine | total | per-pair total | speed-up |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n");
  for (const json& r : results) {
    if (r.contains("error")) continue;
    const json& s = r["stroke_ms"];
    fmt::print("| {} | {} | {} | {} | {} | {} | {} | {} | {}{} | {:.0f}x |\n", r["name"].get<std::string>(),
               r["strokes"].size(), ms(r["pairs"]), ms(s["sampling"]), ms(s["field"]), ms(s["isolines"]),
               ms(s["refine"]), ms(s["total"], true), ms(r["per_pair_total_ms"]),
               r["baseline_extrapolated"].get<bool>() ? " (extrapolated)" : "",
               r["ratio"]["median"].is_null() ? 0.0 : r["ratio"]["median"].get<double>());
  }
  fmt::print(
      "\nper-pair: the paper's method (one Dirichlet factorization and solve per pair) on the same strokes; "
      "\"extrapolated\": {} pair(s) per stroke timed, scaled to the stroke's pairs.\n",
      options.baseline_pairs);
  fmt::print(
      "\n## The paper's Table I (dual-core 3 GHz, 2011; ms)\n\n| model | vertices | sampling | field | isolines | "
      "total "
      "|\n|---|---|---|---|---|---|\n| Cow | 6,938 | 172 | 141 | 3 | 316 |\n| Feline | 49,864 | 952 | 921 | 49 | "
      "1,922 |\n");
}

}  // namespace

int run_bench(const BenchOptions& options) {
  if (!options.child.empty()) {
    json result = measure(options, options.child);
    fmt::print("{}\n", result.dump());
    std::fflush(stdout);
    return 0;
  }
  fmt::print("# icutter bench\n\n{}, {} hardware threads; Release build; data: {}\n", cpu_name(),
             std::thread::hardware_concurrency(),
             options.data_dir.empty() ? "(none: built-in shapes)" : options.data_dir);
  std::vector<json> results;
  for (const std::string& size : options.sizes) {
    fmt::print(stderr, "bench: {} ...\n", size);
    std::string command = shell_quote(fs::read_symlink("/proc/self/exe").string()) + " bench --child " +
                          shell_quote(size) + " --repeats " + std::to_string(options.repeats) + " --baseline-pairs " +
                          std::to_string(options.baseline_pairs);
    if (!options.data_dir.empty()) command += " --data " + shell_quote(options.data_dir);
    if (!options.work_dir.empty()) command += " --work " + shell_quote(options.work_dir);
    std::FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) throw Error(Status::IoError, "cannot start the benchmark child process");
    std::string output;
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, pipe)) output += buffer;
    const int status = pclose(pipe);
    // The child prints one JSON line last; anything before it is not ours.
    while (!output.empty() && output.back() == '\n') output.pop_back();
    const std::string last = output.substr(output.rfind('\n') == std::string::npos ? 0 : output.rfind('\n') + 1);
    json result;
    try {
      result = json::parse(last);
    } catch (const json::exception&) {
      result = {{"size", size}, {"error", "the child process failed (status " + std::to_string(status) + ")"}};
    }
    if (status != 0 && !result.contains("error"))
      result["error"] = "the child process failed (status " + std::to_string(status) + ")";
    if (result.contains("error")) fmt::print(stderr, "bench: {}: {}\n", size, result["error"].get<std::string>());
    results.push_back(std::move(result));
  }
  print_tables(results, options);
  if (!options.json.empty()) write_file_atomic(options.json, json(results).dump(1) + "\n");
  bool ok = true;
  for (const json& r : results) ok = ok && !r.contains("error");
  return ok ? 0 : 1;
}

}  // namespace icutter::bench
