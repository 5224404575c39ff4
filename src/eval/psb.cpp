#include "icutter/psb.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <map>
#include <regex>

#include "icutter/status.h"

namespace icutter {

namespace fs = std::filesystem;

const std::vector<std::string>& psb_categories() {
  static const std::vector<std::string> names = {
      "Human", "Cup",  "Glasses", "Airplane", "Ant",       "Chair", "Octopus", "Table",   "Teddy", "Hand",
      "Plier", "Fish", "Bird",    "Spring",   "Armadillo", "Bust",  "Mech",    "Bearing", "Vase",  "Fourleg"};
  return names;
}

std::string psb_category(int id) {
  if (id < 1 || id > 400) return "";
  const std::string& name = psb_categories()[(id - 1) / 20];
  return name == "Spring" ? "" : name;
}

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// <dir>/<id>_<k>.seg by k.
std::vector<fs::path> segmentations(const fs::path& dir, int id) {
  std::map<int, fs::path> by_k;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return {};
  const std::regex name(std::to_string(id) + "_([0-9]+)\\.seg");
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    std::smatch m;
    const std::string file = entry.path().filename().string();
    if (std::regex_match(file, m, name)) by_k[std::stoi(m[1])] = entry.path();
  }
  std::vector<fs::path> out;
  for (auto& [k, path] : by_k) out.push_back(path);
  return out;
}

}  // namespace

bool in_split(int id, PsbSplit split) {
  const int k = (id - 1) % 20;
  switch (split) {
    case PsbSplit::Tune:
      return k >= 0 && k <= 3;
    case PsbSplit::Judge:
      return k >= 4 && k <= 7;
    default:
      return true;
  }
}

PsbSplit parse_psb_split(const std::string& name) {
  if (name == "all") return PsbSplit::All;
  if (name == "tune") return PsbSplit::Tune;
  if (name == "judge") return PsbSplit::Judge;
  throw Error(Status::InvalidCutFile, "the split must be all, tune or judge, not \"" + name + "\"");
}

std::vector<PsbModel> psb_models(const fs::path& psb, const fs::path& seg_dir, const std::string& category) {
  const fs::path off = psb / "off";
  std::error_code ec;
  if (!fs::is_directory(off, ec)) throw Error(Status::FileNotFound, "no PSB mesh folder " + off.string());
  const fs::path segs = seg_dir.empty() ? psb / "seg" : seg_dir;
  std::map<std::string, std::vector<PsbModel>> by_category;
  std::vector<int> ids;
  for (const auto& entry : fs::directory_iterator(off, ec)) {
    const std::string stem = entry.path().stem().string();
    if (entry.path().extension() != ".off" || stem.empty() ||
        !std::all_of(stem.begin(), stem.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
      continue;
    ids.push_back(std::stoi(stem));
  }
  std::sort(ids.begin(), ids.end());
  for (int id : ids) {
    PsbModel m{id, psb_category(id), off / (std::to_string(id) + ".off"), segmentations(segs / std::to_string(id), id)};
    if (m.category.empty() || m.humans.empty()) continue;
    if (!category.empty() && lower(category) != lower(m.category)) continue;
    by_category[m.category].push_back(std::move(m));
  }
  std::vector<PsbModel> out;
  for (std::size_t round = 0;; ++round) {
    bool any = false;
    for (const std::string& name : psb_categories())
      if (auto it = by_category.find(name); it != by_category.end() && round < it->second.size())
        out.push_back(it->second[round]), any = true;
    if (!any) break;
  }
  return out;
}

fs::path psb_all_humans(const fs::path& psb) {
  const fs::path archive = psb / "seg_all_humans.tar.xz";
  std::error_code ec;
  if (!fs::exists(archive, ec)) return psb / "seg";
  const auto size = fs::file_size(archive, ec);
  const fs::path target = fs::temp_directory_path() / ("icutter_psb_humans_" + std::to_string(size));
  const fs::path done = target / ".unpacked";
  if (fs::exists(done, ec)) return target;
  // Unpacked into a folder of this process's own, then renamed into place: processes that
  // race (tests in parallel) each unpack, and the first rename wins.
  const fs::path partial = target.string() + ".partial" + std::to_string(::getpid());
  fs::remove_all(partial, ec);
  fs::create_directories(partial, ec);
  if (ec) throw Error(Status::IoError, "cannot create " + partial.string() + ": " + ec.message());
  // tar itself, with the paths as arguments: no shell sees them.
  const std::string a = archive.string(), p = partial.string();
  const char* argv[] = {"tar", "-xJf", a.c_str(), "-C", p.c_str(), nullptr};
  pid_t child = -1;
  int status = -1;
  const bool ran = ::posix_spawnp(&child, "tar", nullptr, nullptr, const_cast<char* const*>(argv), environ) == 0 &&
                   ::waitpid(child, &status, 0) == child;
  if (!ran || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fs::remove_all(partial, ec);
    throw Error(Status::IoError, "cannot unpack " + archive.string() + " with tar");
  }
  if (std::FILE* marker = std::fopen((partial / ".unpacked").c_str(), "w")) std::fclose(marker);
  fs::rename(partial, target, ec);
  if (ec) fs::remove_all(partial, ec);  // another process was first
  if (!fs::exists(done, ec))
    throw Error(Status::IoError, "cannot move the unpacked segmentations to " + target.string());
  return target;
}

}  // namespace icutter
