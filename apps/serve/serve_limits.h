// What one client may make `icutter serve` hold: every body, every stroke, the document,
// its undo history and the state folder are bounded, so that no request (a page's, a
// script's, or a hostile one's) can fill the memory or the disk.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

namespace icutter::serve {

struct Limits {
  std::uint64_t max_upload_bytes = 512ull << 20;  // a mesh upload's body (413 past it)
  std::uint64_t max_json_bytes = 16ull << 20;     // every other body (413 past it)
  int max_stroke_points = 10'000;                 // a page stroke has a point every 1.5 px
  int max_strokes_per_cut = 64;
  std::int64_t max_document_points = 500'000;  // all strokes of the accepted and pending cuts
  std::size_t max_name_bytes = 200;            // part names and upload file names
  // Undo entries share the cuts they have in common; past this many bytes (or entries) of
  // what they hold alone, the oldest are forgotten.
  std::uint64_t max_history_bytes = 64ull << 20;
  std::size_t max_history_entries = 500;
  // The state folder: uploaded meshes (oldest removed first past the size) and autosaves
  // (the oldest past the count); the open document's are always kept.
  std::uint64_t max_uploads_bytes = 2ull << 30;
  std::size_t max_autosaves = 200;
  // Files written this recently are never removed: another server may use the same folder.
  std::chrono::seconds keep_recent{3600};
};

// Whether `text` is valid UTF-8 (names are checked before anything changes).
bool is_utf8(const std::string& text);
// Throws InvalidCutFile unless `name` is UTF-8 and at most `max_bytes` long.
void check_name(const std::string& name, std::size_t max_bytes, const std::string& what);

}  // namespace icutter::serve
