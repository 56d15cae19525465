#include "common/file/json_locator.h"

#include <string_view>

namespace ca {

TextPosition text_position(std::string_view text, std::size_t offset) {
  TextPosition pos;
  const std::size_t end = offset < text.size() ? offset : text.size();
  for (std::size_t i = 0; i < end; ++i) {
    if (text[i] == '\n') {
      ++pos.line;
      pos.column = 1;
    } else {
      ++pos.column;
    }
  }
  return pos;
}

std::string json_pointer_escape(std::string_view key) {
  std::string out;
  out.reserve(key.size());
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

namespace {

// One open object or array while scanning.
struct Frame {
  bool object = false;
  std::string pointer;
  std::size_t index = 0;    // arrays: the element being read
  bool expect_key = false;  // objects: the next string is a key
};

constexpr std::string_view kTokenEnd = ",]} \t\r\n";

}  // namespace

// A single pass that follows nesting and strings only; numbers and literals are skipped to
// the next delimiter. The text is valid JSON, so no error handling is needed beyond not
// running off the end.
JsonLocator::JsonLocator(std::string_view text, KeyDecoder decode_key) {
  std::vector<Frame> stack;
  std::string value_pointer;  // the pointer of the next value
  int line = 1;
  std::size_t i = text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;

  // Object members are recorded at their key; array elements and the root where they start.
  auto start_value = [&] {
    if (stack.empty() || !stack.back().object) record(value_pointer, line);
  };

  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (c == ' ' || c == '\t' || c == '\r' || c == ':') {
      ++i;
    } else if (c == '"') {
      const std::size_t start = i++;
      const int start_line = line;
      while (i < text.size() && text[i] != '"') {
        if (text[i] == '\\') ++i;
        ++i;
      }
      ++i;
      if (!stack.empty() && stack.back().object && stack.back().expect_key) {
        const std::string key = decode_key(text.substr(start, i - start));
        value_pointer = stack.back().pointer + "/" + json_pointer_escape(key);
        record(value_pointer, start_line);
        stack.back().expect_key = false;
      } else {
        start_value();
      }
    } else if (c == '{' || c == '[') {
      start_value();
      stack.push_back({c == '{', value_pointer, 0, c == '{'});
      if (c == '[') value_pointer += "/0";
      ++i;
    } else if (c == '}' || c == ']') {
      if (!stack.empty()) stack.pop_back();
      ++i;
    } else if (c == ',') {
      if (!stack.empty()) {
        Frame& top = stack.back();
        if (top.object) {
          top.expect_key = true;
        } else {
          value_pointer = top.pointer + "/" + std::to_string(++top.index);
        }
      }
      ++i;
    } else {
      start_value();
      while (i < text.size() && kTokenEnd.find(text[i]) == std::string_view::npos) ++i;
    }
  }
}

void JsonLocator::record(const std::string& pointer, int line) {
  auto [it, inserted] = lines_.try_emplace(pointer, line);
  if (!inserted) {
    duplicates_.push_back({pointer, it->second, line});
    it->second = line;  // parsers keep the last of duplicate keys
  }
}

int JsonLocator::line(const std::string& pointer) const {
  auto it = lines_.find(pointer);
  return it == lines_.end() ? 0 : it->second;
}

int JsonLocator::line_or_parent(std::string pointer) const {
  for (;;) {
    if (int l = line(pointer); l > 0) return l;
    if (pointer.empty()) return 0;
    pointer.erase(pointer.rfind('/'));
  }
}

}  // namespace ca
