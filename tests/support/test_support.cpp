#include "support/test_support.h"

#include <cstdlib>

namespace icutter::test {

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("ICUTTER_DATA"); env && *env) return env;
  return std::filesystem::path(ICUTTER_SOURCE_DIR) / ".." / "shared" / "data";
}

std::filesystem::path data_file(const std::string& relative) {
  std::filesystem::path path = data_dir() / relative;
  return std::filesystem::exists(path) ? path : std::filesystem::path();
}

std::filesystem::path temp_dir(const std::string& name) {
  std::filesystem::path dir = std::filesystem::temp_directory_path() / ("icutter_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace icutter::test
