#include "common/file/text_file.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

namespace ca {

std::optional<std::string> read_text_file(const std::filesystem::path& file, std::string* reason) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    *reason = "it is a folder, not a file";
    return std::nullopt;
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    *reason = std::strerror(errno);
    return std::nullopt;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    *reason = std::strerror(errno);
    return std::nullopt;
  }
  return std::move(text).str();
}

}  // namespace ca
