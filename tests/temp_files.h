// For the tests of atomic writes: the temporaries left beside an output (NAME.tmp...).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace ca::test {

inline std::vector<std::filesystem::path> leftover_temps(const std::filesystem::path& output) {
  std::vector<std::filesystem::path> found;
  const std::filesystem::path dir = output.has_parent_path() ? output.parent_path() : ".";
  const std::string prefix = output.filename().string() + ".tmp";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
    if (entry.path().filename().string().rfind(prefix, 0) == 0) found.push_back(entry.path());
  return found;
}

}  // namespace ca::test
