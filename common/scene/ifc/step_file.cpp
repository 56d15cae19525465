#include "common/scene/ifc/step_file.h"

#include <algorithm>
#include <cctype>
#include <vector>

#include "common/base/messages.h"

namespace ca {

FileLoc StepFile::loc(int entity_id) const {
  const auto it = records.find(entity_id);
  return {file, it == records.end() ? 0 : it->second.line};
}

namespace {

// "#57". (Built without `"#" + std::to_string`, on which GCC 12 warns falsely, -Wrestrict.)
std::string entity_ref(long long id) {
  std::string s = std::to_string(id);
  s.insert(s.begin(), '#');
  return s;
}

// A cursor over the text that counts lines and skips blanks and /* comments */.
class Cursor {
 public:
  Cursor(std::string file, std::string_view text) : file_(std::move(file)), text_(text) {}

  int line() const { return line_; }
  int next_line() { return skip_blanks(), line_; }  // of what comes next
  bool at_end() { return skip_blanks(), pos_ >= text_.size(); }
  char peek() { return skip_blanks(), pos_ < text_.size() ? text_[pos_] : '\0'; }

  char take() {
    const char c = text_[pos_++];
    if (c == '\n') ++line_;
    return c;
  }

  // A keyword or entity name: letters, digits, '_' and '-'.
  std::string word() {
    skip_blanks();
    std::string w;
    while (pos_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) ||
                                   text_[pos_] == '_' || text_[pos_] == '-'))
      w += static_cast<char>(std::toupper(static_cast<unsigned char>(take())));
    return w;
  }

  long long number() {
    skip_blanks();
    long long n = -1;
    while (pos_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[pos_]))) {
      n = (n < 0 ? 0 : n) * 10 + (take() - '0');
      if (n > 2'000'000'000) fail(line_, "entity id is too large");
    }
    return n;
  }

  void expect(char c, const std::string& context) {
    const int at = line_;
    if (peek() != c) {
      fail(at, "expected " + shown(c) + " " + context + ", got " + shown(peek()));
    }
    take();
  }

  // A string 'like ''this'''; the opening quote is next.
  std::string string_literal(int record_line) {
    take();
    std::string s;
    while (true) {
      if (pos_ >= text_.size()) fail(record_line, "a string is not closed before the end of file");
      const char c = take();
      if (c == '\'') {
        if (pos_ < text_.size() && text_[pos_] == '\'') {
          s += take();
          continue;
        }
        return s;
      }
      s += c;
    }
  }

  // The arguments after '(' up to the matching ')': references and the first string seen.
  struct Arguments {
    std::vector<std::pair<long long, int>> references;  // id, line
    std::string first_string;
  };
  Arguments arguments(int record_line, const std::string& what) {
    Arguments args;
    bool have_string = false;
    int depth = 0;
    while (true) {
      if (pos_ >= text_.size())
        fail(record_line, what + ": its parentheses are not closed before the end of file");
      const char c = text_[pos_];
      if (c == '\'') {
        std::string s = string_literal(record_line);
        if (!have_string) args.first_string = std::move(s), have_string = true;
        continue;
      }
      if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '*') {
        skip_blanks();
        continue;
      }
      if (c == ';' && depth > 0)
        fail(line_, what + ": ';' before its parentheses are closed (" + std::to_string(depth) +
                        " still open)");
      take();
      if (c == '(') ++depth;
      if (c == ')' && --depth == 0) return args;
      if (c == '#') {
        const int at = line_;
        const long long id = number();
        if (id < 0) fail(at, what + ": '#' not followed by an entity id");
        args.references.push_back({id, at});
      }
    }
  }

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw InputError(FileLoc{file_, line}, what);
  }

  std::string shown_next() { return shown(peek()); }

 private:
  static std::string shown(char c) {
    if (c == '\0') return "the end of file";
    std::string s(3, '\'');
    s[1] = c;
    return s;
  }

  void skip_blanks() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (std::isspace(static_cast<unsigned char>(c))) {
        take();
      } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '*') {
        const int start = line_;
        take(), take();
        while (pos_ + 1 < text_.size() && !(text_[pos_] == '*' && text_[pos_ + 1] == '/')) take();
        if (pos_ + 1 >= text_.size()) fail(start, "a comment /* is not closed");
        take(), take();
      } else {
        return;
      }
    }
  }

  std::string file_;
  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

void read_header(Cursor& c, StepFile* step) {
  if (c.word() != "ISO-10303-21") {
    c.fail(c.line(), "not an IFC (STEP, ISO 10303-21) file: it must start with \"ISO-10303-21;\"");
  }
  c.expect(';', "after ISO-10303-21");
  if (c.word() != "HEADER") c.fail(c.line(), "expected the HEADER section");
  c.expect(';', "after HEADER");
  int schema_line = 0;
  while (true) {
    const int at = c.next_line();
    const std::string name = c.word();
    if (name.empty()) c.fail(at, "expected a header entry or ENDSEC, got " + c.shown_next());
    if (name == "ENDSEC") break;
    if (c.peek() != '(') c.fail(at, "expected '(' after " + name);
    const Cursor::Arguments args = c.arguments(at, name);
    c.expect(';', "after " + name + "(...)");
    if (name == "FILE_SCHEMA") step->schema = args.first_string, schema_line = at;
  }
  c.expect(';', "after ENDSEC");
  if (schema_line == 0) c.fail(c.line(), "the header has no FILE_SCHEMA");
  std::string upper = step->schema;
  std::transform(upper.begin(), upper.end(), upper.begin(),
                 [](unsigned char ch) { return std::toupper(ch); });
  // IFC4 and its addenda (IFC4 ADD1, ADD2); IFC4X1 and later change entities the library
  // reads with IFC4's attributes, and IFC2X3 differs in most of them.
  const bool ifc4 = upper.rfind("IFC4", 0) == 0 && upper.rfind("IFC4X", 0) != 0;
  if (!ifc4) {
    c.fail(schema_line, "FILE_SCHEMA " + quote(step->schema) +
                            " is not supported: only IFC4 files are read (export the model as "
                            "IFC4, e.g. the \"IFC4 Reference View\" or \"Design Transfer View\")");
  }
}

void read_data(Cursor& c, StepFile* step, std::vector<std::pair<int, Cursor::Arguments>>* refs) {
  if (c.word() != "DATA") c.fail(c.line(), "expected the DATA section after the header");
  c.expect(';', "after DATA");
  while (true) {
    const int at = c.next_line();
    if (c.peek() != '#') {
      const std::string w = c.word();
      if (w == "ENDSEC") break;
      c.fail(at, "expected a record \"#id=ENTITY(...);\" or ENDSEC, got " +
                     (w.empty() ? c.shown_next() : quote(w)));
    }
    c.take();
    const long long id = c.number();
    if (id < 0) c.fail(at, "'#' not followed by an entity id");
    const std::string what = entity_ref(id);
    c.expect('=', "after " + what);
    StepFile::Record record;
    record.line = at;
    if (c.peek() == '(') {
      record.type = "(complex)";  // a complex instance: (A(...) B(...))
    } else {
      record.type = c.word();
      if (record.type.empty()) c.fail(at, what + ": expected an entity name after '='");
      if (c.peek() != '(') c.fail(at, what + " " + record.type + ": expected '(' after the name");
    }
    Cursor::Arguments args = c.arguments(at, what + "=" + record.type);
    c.expect(';', "after " + what + "=" + record.type + "(...)");
    const auto [it, fresh] = step->records.emplace(static_cast<int>(id), record);
    if (!fresh) {
      c.fail(at,
             what + " is defined twice (first at line " + std::to_string(it->second.line) + ")");
    }
    refs->push_back({static_cast<int>(id), std::move(args)});
  }
  c.expect(';', "after ENDSEC");
  if (c.word() != "END-ISO-10303-21") c.fail(c.line(), "expected END-ISO-10303-21; after DATA");
}

}  // namespace

StepFile scan_step_file(const std::filesystem::path& file, std::string_view text) {
  StepFile step;
  step.file = file.string();
  Cursor c(step.file, text);
  read_header(c, &step);
  std::vector<std::pair<int, Cursor::Arguments>> refs;
  read_data(c, &step, &refs);
  for (const auto& [id, args] : refs) {
    for (const auto& [target, line] : args.references) {
      if (target > 2'000'000'000 || !step.records.count(static_cast<int>(target))) {
        const StepFile::Record& r = step.records.at(id);
        c.fail(line, entity_ref(id) + "=" + r.type + " refers to #" + std::to_string(target) +
                         ", which the file does not define");
      }
    }
  }
  if (step.records.empty()) c.fail(0, "the DATA section is empty");
  return step;
}

}  // namespace ca
