// Helpers shared by the tests: where the real data lives, and skipping when it is absent.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace icutter::test {

// $ICUTTER_DATA, else ../shared/data beside the source tree.
std::filesystem::path data_dir();

// The path of a file under the data folder, or an empty path when the folder is absent
// (tests then GTEST_SKIP with a message that names what is missing).
std::filesystem::path data_file(const std::string& relative);

// A fresh temporary folder for one test.
std::filesystem::path temp_dir(const std::string& name);

}  // namespace icutter::test

// Skips the current test, saying which data file is missing.
#define ICUTTER_REQUIRE_DATA(path_var, relative)                                                     \
  const std::filesystem::path path_var = ::icutter::test::data_file(relative);                        \
  if (path_var.empty())                                                                              \
  GTEST_SKIP() << "skipped: " << (relative) << " not found under " << ::icutter::test::data_dir()     \
               << " (set ICUTTER_DATA to the shared data folder)"
