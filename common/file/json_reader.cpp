#include "common/file/json_reader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "common/file/text_file.h"

namespace ca {

namespace {

std::string decode_key(std::string_view quoted_key) {
  return Json::parse(quoted_key).get<std::string>();
}

// "[json.exception.parse_error.101] parse error at line 2, column 10: syntax error ..." ->
// "syntax error ..." (we give the position ourselves).
std::string parse_error_reason(const std::string& what) {
  const std::size_t at = what.find("parse error");
  if (at != std::string::npos) {
    const std::size_t colon = what.find(": ", at);
    if (colon != std::string::npos) return what.substr(colon + 2);
  }
  const std::size_t bracket = what.find("] ");
  return bracket == std::string::npos ? what : what.substr(bracket + 2);
}

std::string last_segment(const std::string& pointer) {
  std::string key = pointer.substr(pointer.rfind('/') + 1);
  std::string out;
  for (std::size_t i = 0; i < key.size(); ++i) {
    if (key[i] == '~' && i + 1 < key.size()) {
      out += key[i + 1] == '1' ? '/' : '~';
      ++i;
    } else {
      out += key[i];
    }
  }
  return out;
}

}  // namespace

std::string json_type_phrase(const Json& value) {
  switch (value.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::object:
      return "an object";
    case Json::value_t::array:
      return "an array";
    case Json::value_t::string:
      return "a string";
    case Json::value_t::boolean:
      return "a boolean";
    case Json::value_t::binary:
      return "binary data";
    case Json::value_t::discarded:
      return "nothing";
    default:
      return "a number";
  }
}

// ---- JsonDocument ----

JsonDocument::JsonDocument(const std::filesystem::path& file) : file_(file.string()) {
  std::string reason;
  std::optional<std::string> text = read_text_file(file, &reason);
  if (!text) throw InputError(FileLoc{file_}, "cannot read the file: " + reason);
  text_ = std::move(*text);
  parse();
}

JsonDocument::JsonDocument(std::string file, std::string text)
    : file_(std::move(file)), text_(std::move(text)) {
  parse();
}

void JsonDocument::parse() {
  // A NUL byte ends the text for the parser, but not for the locator below: refuse it.
  if (const std::size_t nul = text_.find('\0'); nul != std::string::npos) {
    const TextPosition pos = text_position(text_, nul);
    throw InputError(FileLoc{file_, pos.line}, "malformed JSON at column " +
                                                   std::to_string(pos.column) +
                                                   ": a NUL byte (this is not a text file)");
  }
  try {
    json_ = Json::parse(text_);
  } catch (const Json::parse_error& e) {
    const TextPosition pos = text_position(text_, e.byte > 0 ? e.byte - 1 : 0);
    throw InputError(FileLoc{file_, pos.line}, "malformed JSON at column " +
                                                   std::to_string(pos.column) + ": " +
                                                   parse_error_reason(e.what()));
  } catch (const Json::out_of_range& e) {
    // "number overflow parsing '1e999'": no position, so find the number in the text.
    const std::string what = e.what();
    const std::size_t open = what.find('\''), close = what.rfind('\'');
    int line = 0;
    if (open != std::string::npos && close > open) {
      const std::size_t at = text_.find(what.substr(open + 1, close - open - 1));
      if (at != std::string::npos) line = text_position(text_, at).line;
    }
    throw InputError(FileLoc{file_, line}, "malformed JSON: " + parse_error_reason(what));
  }
  try {
    locator_.emplace(text_, &decode_key);
  } catch (const Json::exception& e) {  // a key the parser took but the locator cannot decode
    throw InputError(FileLoc{file_}, "malformed JSON: " + parse_error_reason(e.what()));
  }
  if (!locator_->duplicates().empty()) {
    const JsonLocator::Duplicate& d = locator_->duplicates().front();
    throw InputError(FileLoc{file_, d.line},
                     "field " + quote(last_segment(d.pointer)) + " appears twice (first at line " +
                         std::to_string(d.first_line) + "); remove one of them");
  }
}

JsonNode JsonDocument::root() const { return JsonNode(*this, json_, "", "", ""); }

// ---- JsonNode ----

JsonNode::JsonNode(const JsonDocument& doc, const Json& value, std::string pointer,
                   std::string owner, std::string name)
    : doc_(&doc),
      value_(&value),
      pointer_(std::move(pointer)),
      owner_(std::move(owner)),
      name_(std::move(name)) {}

FileLoc JsonNode::loc() const { return {doc_->file(), doc_->locator().line_or_parent(pointer_)}; }

std::string JsonNode::label() const {
  if (name_.empty()) return owner_.empty() ? "the document" : owner_;
  return owner_prefix() + quote(name_);
}

std::string JsonNode::owner_prefix() const { return owner_.empty() ? "" : owner_ + ": "; }

void JsonNode::fail(const std::string& message) const { throw InputError(loc(), message); }

JsonNode JsonNode::owned_by(std::string owner) const {
  return JsonNode(*doc_, *value_, pointer_, std::move(owner), "");
}

JsonNode JsonNode::child(const Json& value, std::string_view key) const {
  return JsonNode(*doc_, value, pointer_ + "/" + json_pointer_escape(key), owner_,
                  name_.empty() ? std::string(key) : name_ + "." + std::string(key));
}

void JsonNode::expect_fields(std::initializer_list<std::string_view> known,
                             std::string_view what) const {
  if (!value_->is_object()) fail(label() + " must be an object, got " + json_type_phrase(*value_));
  const std::vector<std::string> names(known.begin(), known.end());
  std::optional<std::pair<int, std::string>> first_unknown;
  for (const auto& [key, value] : value_->items()) {
    if (std::find(names.begin(), names.end(), key) != names.end()) continue;
    const int line = doc_->locator().line(pointer_ + "/" + json_pointer_escape(key));
    if (!first_unknown || line < first_unknown->first) first_unknown.emplace(line, key);
  }
  if (first_unknown) {
    throw InputError(FileLoc{doc_->file(), first_unknown->first},
                     "unknown field " + quote(first_unknown->second) + " in " + std::string(what) +
                         did_you_mean(first_unknown->second, names) +
                         "; known fields: " + join(names));
  }
}

std::optional<JsonNode> JsonNode::find(std::string_view key) const {
  if (!value_->is_object()) fail(label() + " must be an object, got " + json_type_phrase(*value_));
  const auto it = value_->find(key);
  if (it == value_->end()) return std::nullopt;
  return child(*it, key);
}

JsonNode JsonNode::required(std::string_view key) const {
  std::optional<JsonNode> node = find(key);
  if (!node) {
    const std::string full = name_.empty() ? std::string(key) : name_ + "." + std::string(key);
    fail(owner_prefix() + "missing required field " + quote(full));
  }
  return *node;
}

std::vector<std::pair<std::string, JsonNode>> JsonNode::members() const {
  if (!value_->is_object()) fail(label() + " must be an object, got " + json_type_phrase(*value_));
  std::vector<std::pair<std::string, JsonNode>> out;
  for (const auto& [key, value] : value_->items()) out.emplace_back(key, child(value, key));
  // In file order, so that the first problem reported is the first in the file.
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.second.loc().line < b.second.loc().line;
  });
  return out;
}

std::vector<JsonNode> JsonNode::elements() const {
  if (!value_->is_array()) fail(label() + " must be an array, got " + json_type_phrase(*value_));
  std::vector<JsonNode> out;
  for (std::size_t i = 0; i < value_->size(); ++i) {
    out.emplace_back(*doc_, (*value_)[i], pointer_ + "/" + std::to_string(i), owner_,
                     name_ + "[" + std::to_string(i) + "]");
  }
  return out;
}

double JsonNode::number() const {
  if (!value_->is_number()) fail(label() + " must be a number, got " + json_type_phrase(*value_));
  const double v = value_->get<double>();
  if (!std::isfinite(v)) fail(label() + " must be a finite number");
  return v;
}

double JsonNode::number_in(double lo, double hi) const {
  const double v = number();
  if (v < lo || v > hi) {
    fail(label() + " must be in " + format_number(lo) + ".." + format_number(hi) + ", got " +
         format_number(v));
  }
  return v;
}

double JsonNode::positive() const {
  const double v = number();
  if (!(v > 0)) fail(label() + " must be greater than 0, got " + format_number(v));
  return v;
}

bool JsonNode::boolean() const {
  if (!value_->is_boolean()) {
    fail(label() + " must be true or false, got " + json_type_phrase(*value_));
  }
  return value_->get<bool>();
}

std::string JsonNode::string() const {
  if (!value_->is_string()) fail(label() + " must be a string, got " + json_type_phrase(*value_));
  return value_->get<std::string>();
}

std::string JsonNode::one_of(std::initializer_list<std::string_view> choices) const {
  const std::string s = string();
  std::vector<std::string> names;
  for (std::string_view c : choices) {
    if (c == s) return s;
    names.push_back(quote(c));
  }
  std::vector<std::string> plain(choices.begin(), choices.end());
  std::string list = names.back();
  if (names.size() > 1) {
    names.pop_back();
    list = join(names) + " or " + list;
  }
  fail(label() + " must be " + list + ", got " + quote(s) + did_you_mean(s, plain));
}

std::array<double, 3> JsonNode::triple() const {
  if (!value_->is_array()) {
    fail(label() + " must be an array of 3 numbers, got " + json_type_phrase(*value_));
  }
  if (value_->size() != 3) {
    fail(label() + " must be an array of 3 numbers, got " + std::to_string(value_->size()) +
         (value_->size() == 1 ? " element" : " elements"));
  }
  std::array<double, 3> out{};
  const std::vector<JsonNode> items = elements();
  for (std::size_t i = 0; i < 3; ++i) out[i] = items[i].number();
  return out;
}

}  // namespace ca
