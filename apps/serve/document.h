// One open mesh in `icutter serve`: its CutSession, the document state (the accepted cuts
// as FORMATS.md cut specs, part names and visibility, the pending cut), undo/redo and
// the autosave. Not thread-safe: the server serializes every call on one document.
//
// Undo/redo keep states whose cuts are shared, immutable specs: an entry holds pointers to
// the cuts it has in common with its neighbours and only its own new cut, and the history
// is bounded in bytes as well as in entries (Limits). Restoring a state replays its cuts on
// the session (CutSession::reset() + cut/apply), which gives the same labels (replaying a
// cut file on the same mesh gives the same labels). Cut k (0-based) makes label k + 1.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "icutter/cutfile.h"
#include "icutter/session.h"
#include "serve_limits.h"

namespace icutter::serve {

struct PartMeta {
  std::string name;
  bool visible = true;
};

using SpecPtr = std::shared_ptr<const CutSpec>;

struct DocState {
  std::vector<SpecPtr> cuts;    // accepted, in order
  std::vector<PartMeta> parts;  // labels 0..cuts.size(); label 0 is what is left of the mesh
  SpecPtr pending;              // computed but not accepted; null: none
};

class Document {
 public:
  // name: shown to the user; source: where the mesh came from ("demo" or a path);
  // autosave_path: empty for no autosave. Precomputes the session here: a CutSession is
  // built in place and never moved (its ray caster refers to its mesh).
  Document(std::string name, std::string source, Mesh mesh, SessionOptions options, std::string autosave_path,
           Limits limits = {});
  Document(const Document&) = delete;
  Document& operator=(const Document&) = delete;

  const std::string& name() const { return name_; }
  const std::string& source() const { return source_; }
  const std::string& autosave_path() const { return autosave_path_; }
  CutSession& session() { return session_; }
  const DocState& state() const { return current_; }
  int revision() const { return revision_; }
  // Changes whenever the accepted cuts (and so the labels and part meshes) change.
  int segmentation() const { return segmentation_; }

  // Actions. Each one changes the state, records the old one for undo and autosaves;
  // on bad input it throws icutter::Error and changes nothing: TooLarge for a cut or a
  // session past the Limits, InvalidCutFile for a name that is not UTF-8 or too long.
  // Computes the cut `spec` asks for and makes it the pending cut; returns its result JSON.
  nlohmann::json set_pending(const CutSpec& spec);
  void discard();                                      // InvalidCutFile when nothing is pending
  int accept(const std::optional<std::string>& name);  // returns the new label
  void set_part(int label, const std::optional<std::string>& name, std::optional<bool> visible);
  // Removes the cut that made `label` (its faces go back to the part it was cut from) and
  // replays the later cuts; those that no longer cut are dropped too. Returns how many
  // cuts were removed in all. Label 0 cannot be deleted.
  int delete_part(int label);
  void clear();  // no cuts, nothing pending
  // Replaces the cuts with those of a cut file (names from "name"/"visible" when present).
  // Throws when a cut of the file cannot be made, naming it.
  void open_cut_file(const nlohmann::json& file);
  bool undo();  // false when there is nothing to undo
  bool redo();
  bool can_undo() const { return !undo_.empty(); }
  bool can_redo() const { return !redo_.empty(); }
  std::size_t history_entries() const { return undo_.size() + redo_.size(); }
  // Bytes the undo and redo entries hold: their own cut specs (once each), pointers and names.
  std::uint64_t history_bytes() const { return history_bytes_; }

  // Loads the autosave if it exists and was made on a mesh of the same size; returns a
  // line saying what happened (empty when there was none).
  std::string resume();

  // The FORMATS.md cut file of the accepted cuts, with "name"/"visible" per cut, "rest"
  // (label 0), "pending" and "mesh" (what the autosave holds; other tools ignore them).
  nlohmann::json session_file_json() const;
  nlohmann::json state_json();
  const nlohmann::json& pending_cut_json() const { return pending_cut_json_; }  // null if none
  // #triangles, 1 where the pending cut's part is; empty when nothing is pending.
  std::vector<std::uint8_t> pending_mask() const;
  const std::string& autosave_error() const { return autosave_error_; }

 private:
  void commit(DocState next);
  // Restores the last state of `from`, keeping the current one on `to` (undo, redo).
  bool step(std::deque<DocState>& from, std::deque<DocState>& to);
  // Counts `s` into (+1) or out of (-1) the history's bytes.
  void hold(const DocState& s, int sign);
  void check_size(const DocState& s) const;   // the whole document's stroke points
  void check_cut(const CutSpec& spec) const;  // strokes per cut, points per stroke
  // Makes the session and the pending result match `s`; on failure restores the previous
  // state and rethrows.
  void sync(const DocState& s);
  void replay(const std::vector<SpecPtr>& cuts, std::vector<int>* dropped);
  void autosave();
  // check_names: the Limits on names (API input; an autosave of an earlier run is taken as it is).
  DocState parse_session(const nlohmann::json& file, bool check_names) const;
  // Moves the autosave that cannot be resumed aside (so that the next one does not
  // overwrite it); says so.
  std::string keep_aside();

  std::string name_, source_, autosave_path_, autosave_error_;
  Limits limits_;
  CutSession session_;
  DocState current_;
  std::deque<DocState> undo_, redo_;
  std::unordered_map<const CutSpec*, int> held_;  // specs the history holds, and how often
  std::uint64_t history_bytes_ = 0;
  std::vector<SpecPtr> applied_;  // the cuts applied to session_
  SpecPtr pending_spec_;          // the spec the cached result belongs to
  CutResult pending_result_;
  nlohmann::json pending_cut_json_;
  int revision_ = 0;      // every change of the state
  int segmentation_ = 0;  // every change of the applied cuts
  int pieces_segmentation_ = -1;
  std::vector<int> pieces_;  // per label, triangles of its exported (split) mesh
};

nlohmann::json cut_spec_json(const CutSpec& spec);
// Stroke points of a cut spec, and the bytes it holds in memory.
std::int64_t spec_points(const CutSpec& spec);
// JSON as text; a string that is not UTF-8 (a file name from the disk) is written with
// U+FFFD in its place instead of throwing.
std::string json_text(const nlohmann::json& j, int indent = -1);

}  // namespace icutter::serve
