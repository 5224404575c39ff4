#include "eval_command.h"

#include <dlfcn.h>
#include <fmt/core.h>

#include <cstdlib>
#include <filesystem>
#include <regex>

#include "icutter/eval.h"

namespace icutter::cli {

CLI::App* add_eval_subcommand(CLI::App& app, EvalCommand& c) {
  CLI::App* e = app.add_subcommand(
      "eval", "Cut quality on the Princeton Segmentation Benchmark: simulated strokes along human part boundaries");
  e->add_option("psb", c.psb, "PSB folder with off/ and seg/ (default $ICUTTER_DATA/psb, else ../shared/data/psb)");
  e->add_option("--segs", c.segs,
                "Folder of the human segmentations (<id>/<id>_<k>.seg); default: every human, unpacked from "
                "PSB/seg_all_humans.tar.xz when present, else PSB/seg");
  e->add_option("--limit", c.limit, "At most this many stroke cases (the first segmentation of every model first)")
      ->check(CLI::NonNegativeNumber);
  e->add_option("--seed", c.seed, "Seed of the stroke roughening")->capture_default_str();
  e->add_option("--category", c.category, "Only this category (e.g. Human, Fourleg)");
  e->add_option("--split", c.split,
                "Only one set of models: tune ((id - 1) % 20 in 0..3) or judge (4..7), four of every category "
                "each; a change tuned on one is judged on the other")
      ->check(CLI::IsMember({"all", "tune", "judge"}))
      ->capture_default_str();
  std::string known;
  for (const std::string& n : eval_method_names()) known += (known.empty() ? "" : ", ") + n;
  e->add_option("--methods", c.methods,
                "Methods side by side, the first is the default (default: icutter naive cross-boundary uniform "
                "cotangent). Known: " +
                    known + "; several joined by '+' make one method (naive+concavity-mean)")
      ->delimiter(',')
      ->check([](const std::string& name) -> std::string {
        try {
          eval_method(name);
          return "";
        } catch (const std::exception& e) {
          return e.what();
        }
      });
  e->add_option("--variants", c.variants, "Roughened strokes per part")
      ->check(CLI::Range(1, 20))
      ->capture_default_str();
  e->add_option("--offset-px", c.offset_px, "Each variant is shifted off the boundary by up to this many pixels")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  e->add_option("--wobble-px", c.wobble_px, "Amplitude of each variant's low-frequency wobble, at most")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  e->add_option("--end-change", c.end_change,
                "Each variant's ends are cut short or overshoot by up to this fraction of its length")
      ->check(CLI::Range(0.0, 0.9))
      ->capture_default_str();
  e->add_option("--view-fill", c.view_fill,
                "The simulated user's zoom: the true boundary's extent as a fraction of the image height")
      ->check(CLI::Range(0.05, 1.0))
      ->capture_default_str();
  e->add_flag("--no-full", c.no_full, "Skip the full-segmentation mode");
  e->add_flag("--diagnose", c.diagnose,
              "For each failure of the default method, try every candidate isoline: did the choice or the field fail?");
  e->add_flag("--second-stroke", c.second_stroke,
              "After each failure, a second stroke from a view of the boundary the first did not show (both in one "
              "cut): report success within two strokes");
  e->add_option("--report", c.report, "Write a Markdown report with plots and example images into this folder");
  e->add_option("--show", c.show,
                "With --report: also render these cases, each model_human_segment_variant (the example image "
                "bad_367_h7_s5_v0 is case 367_7_5_0)")
      ->delimiter(',')
      ->check([](const std::string& key) -> std::string {
        static const std::regex form(R"([0-9]+_[0-9]+_[0-9]+_[0-9]+)");
        return std::regex_match(key, form) ? "" : "a case is model_human_segment_variant, e.g. 367_7_5_0: " + key;
      });
  e->add_option("-j,--threads", c.threads, "Models in parallel (0: all cores)")->check(CLI::NonNegativeNumber);
  e->add_flag("-q,--quiet", c.quiet, "No line per model");
  return e;
}

namespace {

// The evaluation runs models in parallel: BLAS threads inside each factorization would
// only compete with them (and OpenBLAS's idle threads spin). One BLAS thread, if the
// BLAS in use is OpenBLAS.
void single_threaded_blas() {
  using SetThreads = void (*)(int);
  if (auto set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) set(1);
}

}  // namespace

int run_eval_command(const EvalCommand& c) {
  single_threaded_blas();
  EvalOptions options;
  options.psb = c.psb;
  if (options.psb.empty()) {
    const char* data = std::getenv("ICUTTER_DATA");
    options.psb = std::filesystem::path(data ? data : "../shared/data") / "psb";
  }
  options.seg_dir = c.segs;
  options.limit = c.limit;
  options.seed = c.seed;
  options.category = c.category;
  options.split = parse_psb_split(c.split);
  for (const std::string& name : c.methods) options.methods.push_back(eval_method(name));
  options.variants = c.variants;
  options.offset_px = c.offset_px;
  options.wobble_px = c.wobble_px;
  options.end_change = c.end_change;
  options.view_fill = c.view_fill;
  options.full_segmentation = !c.no_full;
  options.diagnose = c.diagnose;
  options.second_stroke = c.second_stroke;
  options.show = c.show;
  options.threads = c.threads;
  if (!c.quiet) options.progress = [](const std::string& line) { fmt::print(stderr, "{}\n", line); };
  const EvalResults results = run_eval(options);
  fmt::print("{} models, {} stroke cases ({} parts without a view left out), {:.0f} s\n\n{}\n", results.models.size(),
             results.cases.size(), results.parts_without_view, results.seconds, summary_markdown(results));
  if (!c.report.empty()) {
    write_report(results, options, c.report);
    fmt::print("report: {}/README.md\n", c.report);
  }
  fmt::print("{}\n", summary_line(results));
  return 0;
}

}  // namespace icutter::cli
