// Where things are in a JSON text. nlohmann::json gives values but no positions, so error
// messages about an element ("scene.json:12: ...") need this separate map from JSON pointers
// to lines. It only tracks positions: the text must already have been accepted by a real
// JSON parser, which does all the validation.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace ca {

// 1-based line and column of a byte offset (columns count bytes, as nlohmann's do).
struct TextPosition {
  int line = 1;
  int column = 1;
};
TextPosition text_position(std::string_view text, std::size_t offset);

// Escapes one key for a JSON pointer (RFC 6901): "~" -> "~0", "/" -> "~1".
std::string json_pointer_escape(std::string_view key);

class JsonLocator {
 public:
  // A key that occurs twice in one object (JSON parsers silently keep one of them).
  struct Duplicate {
    std::string pointer;
    int first_line = 0;
    int line = 0;
  };

  // `text` must be valid JSON. Keys are decoded with `decode_key`, which gets the raw string
  // token including its quotes and returns the key (so escape handling stays with the parser).
  using KeyDecoder = std::string (*)(std::string_view quoted);
  JsonLocator(std::string_view text, KeyDecoder decode_key);

  // The line of the element at `pointer` ("" is the root, "/materials/jamb/rgb"): for object
  // members the line of the key, for array elements the line where the value starts.
  // 0 when the pointer names nothing in the text.
  int line(const std::string& pointer) const;
  // The line of `pointer`, or of its closest ancestor that exists (for missing fields).
  int line_or_parent(std::string pointer) const;

  const std::vector<Duplicate>& duplicates() const { return duplicates_; }

 private:
  void record(const std::string& pointer, int line);

  std::unordered_map<std::string, int> lines_;
  std::vector<Duplicate> duplicates_;
};

}  // namespace ca
