// The FORMATS.md cut file: a camera and strokes per cut, one or several cuts.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "icutter/session.h"

namespace icutter {

struct CutSpec {
  Camera camera = Camera::look_at(1, 1, {0, 0, 1}, {0, 0, 0}, {0, 1, 0}, 45);
  std::vector<Stroke> strokes;
  // Our extension of FORMATS.md, the key "stroke_cameras": one camera (or null: the cut's)
  // per stroke, for strokes drawn in different views. Empty when the key is absent.
  std::vector<Camera> stroke_cameras;
  bool flip = false;
  int isoline = 0;  // 0: automatic
  std::optional<FieldMethod> method;
};

struct CutFile {
  std::vector<CutSpec> cuts;
};

// Accepts both forms (one cut, or {"version": 1, "cuts": [...]}). Unknown keys are
// ignored; a named key with a wrong type or value throws Error(InvalidCutFile) naming it.
CutFile parse_cut_file(const nlohmann::json& json);
// Also FileNotFound, ParseError, and TooLarge for a file over max_bytes (default 64 MiB:
// about 5 million stroke points).
CutFile read_cut_file(const std::string& path, std::uint64_t max_bytes = 64ull << 20);
nlohmann::json cut_file_json(const CutFile& file);  // the several-cuts form

const char* field_method_name(FieldMethod method);
FieldMethod parse_field_method(const std::string& name);  // throws InvalidCutFile

CutRequest to_request(const CutSpec& spec, std::optional<FieldMethod> method_override = {});

// The FORMATS.md description of one cut (pairs, candidates, choice, part, polylines, timings).
nlohmann::json cut_result_json(const CutSession& session, const CutResult& result, int label);

}  // namespace icutter
