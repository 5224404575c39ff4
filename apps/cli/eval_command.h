// `icutter eval`: cut quality on the Princeton Segmentation Benchmark (include/icutter/eval.h).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace icutter::cli {

struct EvalCommand {
  std::string psb;  // default $ICUTTER_DATA/psb, else ../shared/data/psb
  std::string segs;
  int limit = 0;
  unsigned seed = 1;
  std::string category;
  std::string split = "all";  // all, tune or judge
  std::vector<std::string> methods;
  int variants = 3;
  double offset_px = 4, wobble_px = 4, end_change = 0.15;  // the roughening (EvalOptions)
  double view_fill = 0.45;
  bool no_full = false;
  bool diagnose = false;
  bool second_stroke = false;
  std::string report;
  std::vector<std::string> show;  // cases the report also renders (EvalOptions::show)
  int threads = 0;
  bool quiet = false;
};

// Registers the subcommand's options on `app`; returns the subcommand.
CLI::App* add_eval_subcommand(CLI::App& app, EvalCommand& command);

// Runs it; prints the summary tables and, last, the `psb: ...` line. Returns the exit code.
int run_eval_command(const EvalCommand& command);

}  // namespace icutter::cli
