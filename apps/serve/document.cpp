#include "document.h"

#include <chrono>
#include <filesystem>
#include <fstream>

#include "icutter/io.h"
#include "icutter/status.h"

namespace icutter::serve {

namespace {

using nlohmann::json;

std::string default_name(int label) {
  return label == 0 ? "rest" : "part " + std::to_string(label);
}

PartMeta parse_meta(const json& j, int label, std::size_t max_name_bytes) {
  PartMeta meta{default_name(label), true};
  if (!j.is_object()) return meta;
  if (j.contains("name") && j["name"].is_string()) {
    meta.name = j["name"].get<std::string>();
    check_name(meta.name, max_name_bytes, "the name of part " + std::to_string(label));
  }
  if (j.contains("visible") && j["visible"].is_boolean()) meta.visible = j["visible"].get<bool>();
  return meta;
}

}  // namespace

bool is_utf8(const std::string& text) {
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = s[i];
    std::size_t len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (len == 0 || i + len > n) return false;
    std::uint32_t cp = len == 1 ? c : len == 2 ? c & 0x1f : len == 3 ? c & 0x0f : c & 0x07;
    for (std::size_t k = 1; k < len; ++k) {
      if ((s[i + k] >> 6) != 2) return false;
      cp = (cp << 6) | (s[i + k] & 0x3f);
    }
    // Overlong forms, UTF-16 surrogates and code points past U+10FFFF are not UTF-8.
    static const std::uint32_t least[] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < least[len] || (cp >= 0xd800 && cp <= 0xdfff) || cp > 0x10ffff) return false;
    i += len;
  }
  return true;
}

void check_name(const std::string& name, std::size_t max_bytes, const std::string& what) {
  if (name.size() > max_bytes)
    throw Error(Status::InvalidCutFile, what + " is longer than " + std::to_string(max_bytes) + " bytes");
  if (!is_utf8(name)) throw Error(Status::InvalidCutFile, what + " is not valid UTF-8");
}

json cut_spec_json(const CutSpec& spec) {
  return cut_file_json(CutFile{{spec}})["cuts"][0];
}

std::int64_t spec_points(const CutSpec& spec) {
  std::int64_t n = 0;
  for (const Stroke& stroke : spec.strokes) n += static_cast<std::int64_t>(stroke.size());
  return n;
}

std::string json_text(const json& j, int indent) {
  return j.dump(indent, ' ', false, json::error_handler_t::replace);
}

namespace {

std::uint64_t spec_bytes(const CutSpec& spec) {
  return sizeof(CutSpec) + spec.strokes.size() * sizeof(Stroke) + spec_points(spec) * sizeof(Eigen::Vector2d) +
         spec.stroke_cameras.size() * sizeof(Camera);
}

// What a state holds besides its specs: the pointers and the part names.
std::uint64_t state_bytes(const DocState& s) {
  std::uint64_t bytes = sizeof(DocState) + s.cuts.size() * sizeof(SpecPtr);
  for (const PartMeta& p : s.parts) bytes += sizeof(PartMeta) + p.name.size();
  return bytes;
}

}  // namespace

Document::Document(std::string name, std::string source, Mesh mesh, SessionOptions options, std::string autosave_path,
                   Limits limits)
    : name_(std::move(name)),
      source_(std::move(source)),
      autosave_path_(std::move(autosave_path)),
      limits_(limits),
      session_(std::move(mesh), std::move(options)) {
  current_.parts.push_back({default_name(0), true});
}

void Document::replay(const std::vector<SpecPtr>& cuts, std::vector<int>* dropped) {
  // Only new cuts at the end: apply them on top of what is there.
  const bool extends = cuts.size() >= applied_.size() && std::equal(applied_.begin(), applied_.end(), cuts.begin());
  std::size_t first = applied_.size();
  if (!extends || first != cuts.size()) ++segmentation_;
  if (!extends) {
    session_.reset();
    applied_.clear();
    first = 0;
  }
  const SpecPtr cached = pending_spec_;
  if (first != cuts.size() || !extends) pending_spec_ = nullptr;  // the segmentation changes
  for (std::size_t c = first; c < cuts.size(); ++c) {
    try {
      // The pending result was computed on the cuts applied now: reuse it for the next cut.
      const bool is_pending = extends && c == first && cached && cuts[c] == cached;
      const CutResult result = is_pending ? pending_result_ : session_.cut(to_request(*cuts[c]));
      session_.apply(result);
      applied_.push_back(cuts[c]);
    } catch (const Error& e) {
      if (!dropped) throw Error(e.status(), "cut " + std::to_string(c + 1) + ": " + e.what());
      dropped->push_back(static_cast<int>(c));
    }
  }
}

void Document::sync(const DocState& s) {
  replay(s.cuts, nullptr);
  if (!s.pending) {
    pending_spec_ = nullptr;
    pending_cut_json_ = nullptr;
    return;
  }
  if (s.pending == pending_spec_) return;
  pending_result_ = session_.cut(to_request(*s.pending));
  pending_spec_ = s.pending;
  pending_cut_json_ = cut_result_json(session_, pending_result_, -1);
}

void Document::hold(const DocState& s, int sign) {
  history_bytes_ += sign * static_cast<std::int64_t>(state_bytes(s));
  auto count = [&](const SpecPtr& spec) {
    if (!spec) return;
    int& n = held_[spec.get()];
    if (sign > 0 && n++ == 0) history_bytes_ += spec_bytes(*spec);
    if (sign < 0 && --n == 0) {
      history_bytes_ -= spec_bytes(*spec);
      held_.erase(spec.get());
    }
  };
  for (const SpecPtr& c : s.cuts) count(c);
  count(s.pending);
}

void Document::check_size(const DocState& s) const {
  std::int64_t points = s.pending ? spec_points(*s.pending) : 0;
  for (const SpecPtr& c : s.cuts) points += spec_points(*c);
  if (points > limits_.max_document_points)
    throw Error(Status::TooLarge, "the session would hold " + std::to_string(points) +
                                      " stroke points, more than the limit of " +
                                      std::to_string(limits_.max_document_points));
}

void Document::commit(DocState next) {
  // The points change only with the cuts (shared specs: a pointer comparison), not with a
  // rename or a show/hide.
  if (next.cuts != current_.cuts || next.pending != current_.pending) check_size(next);
  try {
    sync(next);
  } catch (...) {
    sync(current_);  // succeeded before, so it does again
    throw;
  }
  hold(current_, +1);
  undo_.push_back(std::move(current_));
  for (const DocState& r : redo_) hold(r, -1);
  redo_.clear();
  while (!undo_.empty() && (undo_.size() > limits_.max_history_entries || history_bytes_ > limits_.max_history_bytes)) {
    hold(undo_.front(), -1);
    undo_.pop_front();
  }
  current_ = std::move(next);
  ++revision_;
  autosave();
}

void Document::check_cut(const CutSpec& spec) const {
  if (static_cast<int>(spec.strokes.size()) > limits_.max_strokes_per_cut)
    throw Error(Status::TooLarge, "the cut has " + std::to_string(spec.strokes.size()) +
                                      " strokes, more than the limit of " +
                                      std::to_string(limits_.max_strokes_per_cut));
  for (std::size_t k = 0; k < spec.strokes.size(); ++k)
    if (static_cast<int>(spec.strokes[k].size()) > limits_.max_stroke_points)
      throw Error(Status::TooLarge, "stroke " + std::to_string(k) + " has " + std::to_string(spec.strokes[k].size()) +
                                        " points, more than the limit of " + std::to_string(limits_.max_stroke_points));
}

json Document::set_pending(const CutSpec& spec) {
  check_cut(spec);
  DocState next = current_;
  next.pending = std::make_shared<const CutSpec>(spec);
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
  if (name) check_name(*name, limits_.max_name_bytes, "the name");
  DocState next = current_;
  next.cuts.push_back(next.pending);
  next.pending.reset();
  const int label = static_cast<int>(next.cuts.size());
  next.parts.push_back({name && !name->empty() ? *name : default_name(label), true});
  commit(std::move(next));
  return label;
}

void Document::set_part(int label, const std::optional<std::string>& name, std::optional<bool> visible) {
  if (label < 0 || label >= static_cast<int>(current_.parts.size()))
    throw Error(Status::InvalidCutFile, "label must be between 0 and " + std::to_string(current_.parts.size() - 1));
  if (name) check_name(*name, limits_.max_name_bytes, "the name");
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

DocState Document::parse_session(const json& file, bool check_names) const {
  const CutFile cuts = parse_cut_file(file);
  DocState s;
  for (const CutSpec& c : cuts.cuts) s.cuts.push_back(std::make_shared<const CutSpec>(c));
  const std::size_t max_name = check_names ? limits_.max_name_bytes : std::string::npos;
  static const json none;
  const json& rest = file.contains("rest") ? file["rest"] : none;  // a reference: no copy of what it holds
  s.parts.push_back(parse_meta(rest, 0, max_name));
  const json* listed = file.contains("cuts") && file["cuts"].is_array() ? &file["cuts"] : nullptr;
  for (std::size_t c = 0; c < s.cuts.size(); ++c)
    s.parts.push_back(parse_meta(listed ? (*listed)[c] : file, static_cast<int>(c) + 1, max_name));
  if (file.contains("pending") && file["pending"].is_object()) {
    const CutFile pending = parse_cut_file(file["pending"]);
    s.pending = std::make_shared<const CutSpec>(pending.cuts.at(0));
  }
  return s;
}

void Document::open_cut_file(const json& file) {
  DocState s = parse_session(file, true);
  for (const SpecPtr& c : s.cuts) check_cut(*c);
  if (s.pending) check_cut(*s.pending);
  commit(std::move(s));
}

bool Document::step(std::deque<DocState>& from, std::deque<DocState>& to) {
  if (from.empty()) return false;
  sync(from.back());
  hold(current_, +1);
  to.push_back(std::move(current_));
  hold(from.back(), -1);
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
      return "the autosave " + autosave_path_ + " is of another mesh: " + keep_aside();
    DocState s = parse_session(file, false);  // written by an earlier run: its limits may have differed
    sync(s);
    current_ = std::move(s);
    ++revision_;
    return "resumed " + std::to_string(current_.cuts.size()) + " cuts from " + autosave_path_;
  } catch (const std::exception& e) {
    sync(current_);
    return std::string("could not resume from ") + autosave_path_ + " (" + e.what() + "): " + keep_aside();
  }
}

std::string Document::keep_aside() {
  namespace fs = std::filesystem;
  const auto stamp =
      std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  const std::string kept = autosave_path_ + ".unreadable-" + std::to_string(stamp);
  std::error_code ec;
  fs::rename(autosave_path_, kept, ec);
  return ec ? "starting afresh (it could not be moved aside: " + ec.message() + ")"
            : "starting afresh; the old file is kept as " + kept;
}

json Document::session_file_json() const {
  CutFile cuts;
  for (const SpecPtr& c : current_.cuts) cuts.cuts.push_back(*c);
  json file = cut_file_json(cuts);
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
    write_file_atomic(autosave_path_, json_text(session_file_json(), 1) + "\n");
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
