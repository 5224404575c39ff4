#include "document.h"

#include <filesystem>
#include <fstream>

#include "icutter/io.h"
#include "icutter/status.h"

namespace icutter::serve {

namespace {

using nlohmann::json;

constexpr std::size_t kHistoryLimit = 500;

std::string default_name(int label) {
  return label == 0 ? "rest" : "part " + std::to_string(label);
}

PartMeta parse_meta(const json& j, int label) {
  PartMeta meta{default_name(label), true};
  if (!j.is_object()) return meta;
  if (j.contains("name") && j["name"].is_string()) meta.name = j["name"].get<std::string>();
  if (j.contains("visible") && j["visible"].is_boolean()) meta.visible = j["visible"].get<bool>();
  return meta;
}

}  // namespace

json cut_spec_json(const CutSpec& spec) {
  return cut_file_json(CutFile{{spec}})["cuts"][0];
}

Document::Document(std::string name, std::string source, Mesh mesh, SessionOptions options, std::string autosave_path)
    : name_(std::move(name)),
      source_(std::move(source)),
      autosave_path_(std::move(autosave_path)),
      session_(std::move(mesh), std::move(options)) {
  current_.parts.push_back({default_name(0), true});
}

void Document::replay(const std::vector<CutSpec>& cuts, std::vector<int>* dropped) {
  std::vector<json> specs;
  for (const CutSpec& c : cuts) specs.push_back(cut_spec_json(c));
  // Only new cuts at the end: apply them on top of what is there.
  const bool extends = specs.size() >= applied_.size() && std::equal(applied_.begin(), applied_.end(), specs.begin());
  std::size_t first = applied_.size();
  if (!extends || first != cuts.size()) ++segmentation_;
  if (!extends) {
    session_.reset();
    applied_.clear();
    first = 0;
  }
  const json cached = pending_spec_json_;
  if (first != cuts.size() || !extends) pending_spec_json_ = nullptr;  // the segmentation changes
  for (std::size_t c = first; c < cuts.size(); ++c) {
    try {
      // The pending result was computed on the cuts applied now: reuse it for the next cut.
      const bool is_pending = extends && c == first && !cached.is_null() && specs[c] == cached;
      const CutResult result = is_pending ? pending_result_ : session_.cut(to_request(cuts[c]));
      session_.apply(result);
      applied_.push_back(specs[c]);
    } catch (const Error& e) {
      if (!dropped) throw Error(e.status(), "cut " + std::to_string(c + 1) + ": " + e.what());
      dropped->push_back(static_cast<int>(c));
    }
  }
}

void Document::sync(const DocState& s) {
  replay(s.cuts, nullptr);
  if (!s.pending) {
    pending_spec_json_ = nullptr;
    pending_cut_json_ = nullptr;
    return;
  }
  const json spec = cut_spec_json(*s.pending);
  if (spec == pending_spec_json_) return;
  pending_result_ = session_.cut(to_request(*s.pending));
  pending_spec_json_ = spec;
  pending_cut_json_ = cut_result_json(session_, pending_result_, -1);
}

void Document::commit(DocState next) {
  try {
    sync(next);
  } catch (...) {
    sync(current_);  // succeeded before, so it does again
    throw;
  }
  undo_.push_back(std::move(current_));
  if (undo_.size() > kHistoryLimit) undo_.erase(undo_.begin());
  redo_.clear();
  current_ = std::move(next);
  ++revision_;
  autosave();
}

json Document::set_pending(const CutSpec& spec) {
  DocState next = current_;
  next.pending = spec;
  commit(std::move(next));
  return pending_cut_json_;
}

void Document::discard() {
  if (!current_.pending) throw Error(Status::InvalidCutFile, "there is no pending cut to discard");
  DocState next = current_;
  next.pending.reset();
  commit(std::move(next));
}

int Document::accept(const std::optional<std::string>& name) {
  if (!current_.pending) throw Error(Status::InvalidCutFile, "there is no pending cut to accept");
  DocState next = current_;
  next.cuts.push_back(*next.pending);
  next.pending.reset();
  const int label = static_cast<int>(next.cuts.size());
  next.parts.push_back({name && !name->empty() ? *name : default_name(label), true});
  commit(std::move(next));
  return label;
}

void Document::set_part(int label, const std::optional<std::string>& name, std::optional<bool> visible) {
  if (label < 0 || label >= static_cast<int>(current_.parts.size()))
    throw Error(Status::InvalidCutFile, "label must be between 0 and " + std::to_string(current_.parts.size() - 1));
  DocState next = current_;
  if (name) next.parts[label].name = *name;
  if (visible) next.parts[label].visible = *visible;
  commit(std::move(next));
}

int Document::delete_part(int label) {
  if (label == 0) throw Error(Status::InvalidCutFile, "label 0 (what is left of the mesh) cannot be deleted");
  if (label < 1 || label >= static_cast<int>(current_.parts.size()))
    throw Error(Status::InvalidCutFile, "label must be between 1 and " + std::to_string(current_.parts.size() - 1));
  DocState next = current_;
  next.cuts.erase(next.cuts.begin() + (label - 1));
  next.parts.erase(next.parts.begin() + label);
  next.pending.reset();
  std::vector<int> dropped;
  try {
    replay(next.cuts, &dropped);
  } catch (...) {
    sync(current_);
    throw;
  }
  for (auto it = dropped.rbegin(); it != dropped.rend(); ++it) {
    next.cuts.erase(next.cuts.begin() + *it);
    next.parts.erase(next.parts.begin() + *it + 1);
  }
  commit(std::move(next));
  return 1 + static_cast<int>(dropped.size());
}

void Document::clear() {
  DocState next;
  next.parts.push_back(current_.parts.at(0));
  commit(std::move(next));
}

DocState Document::parse_session(const json& file) const {
  const CutFile cuts = parse_cut_file(file);
  DocState s;
  s.cuts = cuts.cuts;
  s.parts.push_back(parse_meta(file.value("rest", json()), 0));
  const json* listed = file.contains("cuts") && file["cuts"].is_array() ? &file["cuts"] : nullptr;
  for (std::size_t c = 0; c < s.cuts.size(); ++c)
    s.parts.push_back(parse_meta(listed ? (*listed)[c] : file, static_cast<int>(c) + 1));
  if (file.contains("pending") && file["pending"].is_object()) {
    const CutFile pending = parse_cut_file(file["pending"]);
    s.pending = pending.cuts.at(0);
  }
  return s;
}

void Document::open_cut_file(const json& file) {
  commit(parse_session(file));
}

bool Document::step(std::vector<DocState>& from, std::vector<DocState>& to) {
  if (from.empty()) return false;
  sync(from.back());
  to.push_back(std::move(current_));
  current_ = std::move(from.back());
  from.pop_back();
  ++revision_;
  autosave();
  return true;
}

bool Document::undo() {
  return step(undo_, redo_);
}
bool Document::redo() {
  return step(redo_, undo_);
}

std::string Document::resume() {
  if (autosave_path_.empty() || !std::filesystem::exists(autosave_path_)) return "";
  try {
    std::ifstream in(autosave_path_, std::ios::binary);
    const json file = json::parse(in);
    const json mesh = file.value("mesh", json::object());
    if (mesh.value("vertices", -1) != session_.mesh().vertex_count() ||
        mesh.value("triangles", -1) != session_.mesh().face_count())
      return "the autosave " + autosave_path_ + " is of another mesh: starting afresh";
    DocState s = parse_session(file);
    sync(s);
    current_ = std::move(s);
    ++revision_;
    return "resumed " + std::to_string(current_.cuts.size()) + " cuts from " + autosave_path_;
  } catch (const std::exception& e) {
    sync(current_);
    return std::string("could not resume from ") + autosave_path_ + " (" + e.what() + "): starting afresh";
  }
}

json Document::session_file_json() const {
  json file = cut_file_json(CutFile{current_.cuts});
  for (std::size_t c = 0; c < current_.cuts.size(); ++c) {
    file["cuts"][c]["name"] = current_.parts[c + 1].name;
    file["cuts"][c]["visible"] = current_.parts[c + 1].visible;
  }
  file["rest"] = {{"name", current_.parts[0].name}, {"visible", current_.parts[0].visible}};
  if (current_.pending) file["pending"] = cut_spec_json(*current_.pending);
  file["mesh"] = {{"name", name_},
                  {"source", source_},
                  {"vertices", session_.mesh().vertex_count()},
                  {"triangles", session_.mesh().face_count()},
                  {"faces", session_.mesh().input_face_count}};
  return file;
}

void Document::autosave() {
  if (autosave_path_.empty()) return;
  try {
    write_file_atomic(autosave_path_, session_file_json().dump(1) + "\n");
    autosave_error_.clear();
  } catch (const std::exception& e) {
    autosave_error_ = e.what();
  }
}

std::vector<std::uint8_t> Document::pending_mask() const {
  std::vector<std::uint8_t> mask;
  if (pending_cut_json_.is_null()) return mask;
  mask.assign(session_.mesh().face_count(), 0);
  for (int f : pending_result_.part_triangles) mask[f] = 1;
  return mask;
}

json Document::state_json() {
  const std::vector<int> face_labels = session_.input_face_labels();
  const int labels = static_cast<int>(current_.parts.size());
  std::vector<int> faces(labels, 0), triangles(labels, 0);
  for (int l : face_labels) ++faces.at(l);
  for (int l : session_.triangle_labels()) ++triangles.at(l);
  if (pieces_segmentation_ != segmentation_) {
    pieces_.assign(labels, 0);
    for (int l = 0; l < labels; ++l) {
      RowMatrixX3d V;
      RowMatrixX3i F;
      session_.split_mesh().part(l, false, V, F);
      pieces_[l] = static_cast<int>(F.rows());
    }
    pieces_segmentation_ = segmentation_;
  }
  const std::vector<double> areas = session_.split_mesh().label_areas();
  json parts = json::array();
  for (int l = 0; l < labels; ++l)
    parts.push_back({{"label", l},
                     {"name", current_.parts[l].name},
                     {"visible", current_.parts[l].visible},
                     {"faces", faces[l]},
                     {"triangles", triangles[l]},
                     {"export_triangles", pieces_[l]},
                     {"area", l < static_cast<int>(areas.size()) ? areas[l] : 0.0}});
  json pending = nullptr;
  if (current_.pending) {
    const json& cut = pending_cut_json_;
    pending = {{"spec", cut_spec_json(*current_.pending)},
               {"segment", cut["segment"]},
               {"chosen", cut["chosen"]},
               {"flip", cut["flip"]},
               {"turned_strokes", cut["turned_strokes"]},
               {"field", cut["field"]},
               {"isolines", cut["isolines"]},
               {"triangles", cut["part"]["triangles"]},
               {"area", cut["part"]["area"]},
               {"segment_area", cut["part"]["segment_area"]},
               {"cut", cut["cut"]},
               {"refined", cut.value("refined", false)},
               {"pairs_used", cut["pairs"]["used"].size()},
               {"pairs_dropped", cut["pairs"]["dropped"].size()},
               {"timings_ms", cut["timings_ms"]}};
  }
  const Mesh& m = session_.mesh();
  return {{"revision", revision_},
          {"segmentation", segmentation_},
          {"mesh",
           {{"name", name_},
            {"source", source_},
            {"vertices", m.vertex_count()},
            {"triangles", m.face_count()},
            {"faces", m.input_face_count},
            {"precompute_ms", session_.precompute_timings().total}}},
          {"parts", parts},
          {"pending", pending},
          {"can_undo", can_undo()},
          {"can_redo", can_redo()},
          {"autosave", autosave_path_},
          {"autosave_error", autosave_error_.empty() ? json(nullptr) : json(autosave_error_)}};
}

}  // namespace icutter::serve
