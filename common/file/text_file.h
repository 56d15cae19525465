// Reading a whole input file as text, with the reason when it cannot be read.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace ca {

// The whole of a text file, or nullopt with the reason (e.g. "No such file or directory",
// "it is a folder, not a file").
std::optional<std::string> read_text_file(const std::filesystem::path& file, std::string* reason);

}  // namespace ca
