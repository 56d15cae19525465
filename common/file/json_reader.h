// Reading a JSON input so that every complaint says where it is:
//   scene.json:12: "scale" must be a number, got a string
//   scene.json:7: unknown field "scael" in the scene (did you mean "scale"?); known fields: ...
// nlohmann::json parses and validates; JsonLocator supplies the lines.
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/base/error.h"
#include "common/base/messages.h"  // the readers of JSON inputs word their messages with it
#include "common/file/json_locator.h"

namespace ca {

using Json = nlohmann::json;

class JsonNode;

// A parsed JSON file and the lines of its elements. Not movable: nodes point into it.
class JsonDocument {
 public:
  // Throws InputError for an unreadable file ("scene.json: cannot read the file: ..."),
  // malformed JSON ("scene.json:3: malformed JSON at column 14: ..."), a number too large for
  // a double, and a key that appears twice in one object.
  explicit JsonDocument(const std::filesystem::path& file);
  // The same from text in memory; `file` is the name used in messages.
  JsonDocument(std::string file, std::string text);
  JsonDocument(const JsonDocument&) = delete;
  JsonDocument& operator=(const JsonDocument&) = delete;

  const std::string& file() const { return file_; }
  const JsonLocator& locator() const { return *locator_; }
  // The root, named `what` in messages about it as a whole (e.g. "the scene").
  JsonNode root() const;

 private:
  void parse();

  std::string file_;
  std::string text_;
  Json json_;
  std::optional<JsonLocator> locator_;
};

// One element of a JsonDocument, with its JSON pointer and how messages name it: `owner` is
// the thing it belongs to (`material "jamb"`, empty at the top) and `name` the dotted path
// below it ("site.latitude", "rgb"). The document must outlive the node.
class JsonNode {
 public:
  JsonNode(const JsonDocument& doc, const Json& value, std::string pointer, std::string owner,
           std::string name);

  const Json& json() const { return *value_; }
  const std::string& pointer() const { return pointer_; }
  FileLoc loc() const;
  // `"site.latitude"`, `material "jamb": "rgb"`, or the owner itself for its own node.
  std::string label() const;
  // "material \"jamb\": " or "" at the top: the start of a message about this owner.
  std::string owner_prefix() const;
  [[noreturn]] void fail(const std::string& message) const;

  // The same element, now named as `owner` (its children are named relative to it).
  JsonNode owned_by(std::string owner) const;

  // Objects. `expect_fields` throws unless this is an object whose keys are all in `known`
  // (the unknown one nearest the top of the file is named, with a suggestion); `what` names
  // the object in that message ("the scene", "\"site\"", "material \"jamb\"").
  void expect_fields(std::initializer_list<std::string_view> known, std::string_view what) const;
  std::optional<JsonNode> find(std::string_view key) const;
  JsonNode required(std::string_view key) const;  // throws "missing required field ..."
  std::vector<std::pair<std::string, JsonNode>> members() const;  // throws unless an object

  // Arrays.
  std::vector<JsonNode> elements() const;  // throws unless an array

  // Values; each throws "<label> must be ..., got ..." when the type or range is wrong.
  double number() const;
  double number_in(double lo, double hi) const;
  double positive() const;  // > 0
  bool boolean() const;
  std::string string() const;
  std::string one_of(std::initializer_list<std::string_view> choices) const;
  std::array<double, 3> triple() const;  // an array of exactly 3 numbers

 private:
  JsonNode child(const Json& value, std::string_view key) const;

  const JsonDocument* doc_;
  const Json* value_;
  std::string pointer_;
  std::string owner_;
  std::string name_;
};

// "a string", "an array", "a number", "a boolean", "an object", "null".
std::string json_type_phrase(const Json& value);

}  // namespace ca
