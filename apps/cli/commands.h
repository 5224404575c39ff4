// The icutter commands; main.cpp only parses the command line and maps errors to exit codes.
#pragma once

#include <optional>
#include <string>

#include "icutter/io.h"

namespace icutter::cli {

struct CutCommand {
  std::string mesh;
  std::string strokes;
  std::string labels;  // .seg output, optional
  std::string json;    // result JSON output, optional
  std::string parts;   // folder for part meshes, optional
  std::string parts_format = "obj";
  bool cap = false;
  std::string method;  // empty: per cut (default icutter)
  LoadOptions load;
  bool quiet = false;
};

// Runs a cut file on a mesh; throws icutter::Error with the failing file in `file`.
int run_cut(const CutCommand& command);

struct DemoCommand {
  std::string out = "out/demo";
  int resolution = 96;
  bool quiet = false;
};

// Writes the demo mesh and its cut file to `out`, then runs `icutter cut` on them.
int run_demo(const DemoCommand& command);

// An error that names the file it is about: "error: <what> (<file>)".
struct FileError {
  std::string what;
  std::string file;
};

}  // namespace icutter::cli
