// The Princeton Segmentation Benchmark's folder layout: off/<id>.off meshes and
// seg/<id>/<id>_<k>.seg human segmentations (one label per face, in .off face order).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace icutter {

// The benchmark's category of a model id (20 consecutive ids each; Spring, 261-280, is not
// part of the benchmark); "" for ids outside the categories.
std::string psb_category(int id);
// The 19 category names in id order.
const std::vector<std::string>& psb_categories();

// Two disjoint sets of the benchmark's models by id, so that a change tuned on one is
// judged on models it was not tuned on: Tune holds the ids with (id - 1) % 20 in 0..3,
// Judge those in 4..7 (four models of every category each, a fifth of the models).
enum class PsbSplit { All, Tune, Judge };
bool in_split(int id, PsbSplit split);
PsbSplit parse_psb_split(const std::string& name);  // "all", "tune", "judge"; InvalidCutFile otherwise

struct PsbModel {
  int id = 0;
  std::string category;
  std::filesystem::path mesh;                 // off/<id>.off
  std::vector<std::filesystem::path> humans;  // <seg dir>/<id>/<id>_<k>.seg, by k
};

// The models of a PSB folder that have a mesh and at least one segmentation under
// seg_dir (default <psb>/seg), ordered so that any prefix spreads over the categories:
// the first model of each category, then the second of each, and so on. category: only
// that one (case-insensitive), "" for all. Throws Error(FileNotFound) when psb/off is
// missing.
std::vector<PsbModel> psb_models(const std::filesystem::path& psb, const std::filesystem::path& seg_dir = {},
                                 const std::string& category = "");

// The folder of every human segmentation: <psb>/seg_all_humans.tar.xz unpacked once (with
// tar) into a folder under the system's temporary directory, which later calls reuse.
// Returns <psb>/seg when there is no archive; throws Error(IoError) when unpacking fails.
std::filesystem::path psb_all_humans(const std::filesystem::path& psb);

}  // namespace icutter
