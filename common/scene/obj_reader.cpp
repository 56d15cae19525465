#include "common/scene/obj_reader.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "common/base/messages.h"
#include "common/file/text_file.h"

namespace ca {

const MtlMaterial* ObjModel::find_library_material(const std::string& name) const {
  for (const MtlMaterial& m : library) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

namespace {

// Logical lines of an OBJ/MTL text: "\r\n" tolerated, "\" at the end joins the next line,
// comments ("#" at the start or after a blank) removed.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}

  // The next logical line and the number of its first physical line; false at the end.
  bool next(std::string_view* line, int* number) {
    if (pos_ >= text_.size()) return false;
    joined_.clear();
    *number = line_ + 1;
    bool continued = true;
    while (continued && pos_ < text_.size()) {
      std::string_view physical = take_physical();
      continued = !physical.empty() && physical.back() == '\\';
      if (continued) physical.remove_suffix(1);
      joined_ += physical;
    }
    *line = strip_comment(joined_);
    return true;
  }

 private:
  std::string_view take_physical() {
    std::size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    std::string_view line = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++line_;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
  }

  static std::string_view strip_comment(std::string_view line) {
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '#' && (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t')) {
        return line.substr(0, i);
      }
    }
    return line;
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 0;
  std::string joined_;
};

bool is_blank(char c) { return c == ' ' || c == '\t'; }

void split(std::string_view line, std::vector<std::string_view>* tokens) {
  tokens->clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_blank(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_blank(line[i])) ++i;
    if (i > start) tokens->push_back(line.substr(start, i - start));
  }
}

// What follows the keyword, trimmed: names (usemtl, newmtl, mtllib) may contain blanks.
std::string rest_after_keyword(std::string_view line) {
  std::size_t i = 0;
  while (i < line.size() && is_blank(line[i])) ++i;
  while (i < line.size() && !is_blank(line[i])) ++i;
  while (i < line.size() && is_blank(line[i])) ++i;
  std::size_t end = line.size();
  while (end > i && is_blank(line[end - 1])) --end;
  return std::string(line.substr(i, end - i));
}

// A number as OBJ writes it; "nan"/"inf" and overflow come back as non-finite values so the
// caller can say so. nullopt when the text is not a number at all.
std::optional<double> parse_double(std::string_view s) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  double value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (end != s.data() + s.size()) return std::nullopt;
  if (ec == std::errc::result_out_of_range) return std::strtod(std::string(s).c_str(), nullptr);
  if (ec != std::errc()) return std::nullopt;
  return value;
}

// Statements that carry nothing we use and need no comment.
const std::set<std::string_view, std::less<>> kIgnored = {
    "vt",  "vn",    "g",        "o",        "s",          "mg",        "usemap", "maplib",
    "lod", "bevel", "c_interp", "d_interp", "shadow_obj", "trace_obj", "ctech",  "stech"};
const std::set<std::string_view, std::less<>> kFreeForm = {"vp",   "cstype", "deg",  "bmat", "step",
                                                           "curv", "curv2",  "surf", "parm", "trim",
                                                           "hole", "scrv",   "sp",   "end",  "con"};

class MtlParser {
 public:
  MtlParser(std::string file, std::vector<MtlMaterial>* library, std::vector<std::string>* warnings)
      : file_(std::move(file)), library_(library), warnings_(warnings) {}

  void parse(std::string_view text) {
    LineReader lines(text);
    std::string_view line;
    int number = 0;
    while (lines.next(&line, &number)) {
      split(line, &tokens_);
      if (tokens_.empty()) continue;
      const FileLoc loc{file_, number};
      if (tokens_[0] == "newmtl") {
        add_material(rest_after_keyword(line), loc);
      } else if (tokens_[0] == "Kd" || tokens_[0] == "Ke") {
        read_colour(loc);
      }
    }
  }

 private:
  void add_material(const std::string& name, const FileLoc& loc) {
    if (name.empty()) throw InputError(loc, "newmtl without a material name");
    for (const MtlMaterial& m : *library_) {
      if (m.name == name) {
        warnings_->push_back(loc.str() + ": material " + quote(name) +
                             " is defined again (first at " + m.defined_at.str() +
                             "); the first definition is used");
        current_.reset();
        return;
      }
    }
    current_ = library_->size();
    library_->push_back({name, loc, {}, {}, {}, {}});
    in_material_ = true;
  }

  void read_colour(const FileLoc& loc) {
    const std::string_view key = tokens_[0];
    if (!in_material_) throw InputError(loc, std::string(key) + " before any newmtl");
    if (!current_) return;  // a repeated definition, ignored
    if (tokens_.size() >= 2 && (tokens_[1] == "spectral" || tokens_[1] == "xyz")) {
      warnings_->push_back(loc.str() + ": " + std::string(key) + " " + std::string(tokens_[1]) +
                           " is not supported; ignored");
      return;
    }
    if (tokens_.size() != 2 && tokens_.size() != 4) {
      throw InputError(loc, std::string(key) + " needs 1 or 3 numbers, got " +
                                std::to_string(tokens_.size() - 1));
    }
    Rgb c;
    for (int i = 0; i < 3; ++i) {
      const std::string_view token = tokens_[tokens_.size() == 2 ? 1 : 1 + i];
      const std::optional<double> v = parse_double(token);
      if (!v)
        throw InputError(loc, std::string(key) + " value " + quote(token) + " is not a number");
      if (!std::isfinite(*v)) throw InputError(loc, std::string(key) + " has a non-finite value");
      c[i] = *v;
    }
    MtlMaterial& m = (*library_)[*current_];
    if (key == "Kd") {
      m.kd = c;
      m.kd_at = loc;
    } else {
      m.ke = c;
      m.ke_at = loc;
    }
  }

  std::string file_;
  std::vector<MtlMaterial>* library_;
  std::vector<std::string>* warnings_;
  std::optional<std::size_t> current_;  // the material being defined, in library_
  bool in_material_ = false;
  std::vector<std::string_view> tokens_;
};

class ObjParser {
 public:
  explicit ObjParser(const std::filesystem::path& file) : path_(file) {
    model_.file = file.string();
  }

  ObjModel parse(std::string_view text) {
    LineReader lines(text);
    std::string_view line;
    int number = 0;
    while (lines.next(&line, &number)) {
      split(line, &tokens_);
      if (!tokens_.empty()) statement(line, FileLoc{model_.file, number});
    }
    check_indices();
    summarise_ignored();
    return std::move(model_);
  }

 private:
  void statement(std::string_view line, const FileLoc& loc) {
    const std::string_view key = tokens_[0];
    if (key == "v") {
      vertex(loc);
    } else if (key == "f") {
      face(loc);
    } else if (key == "usemtl") {
      use_material(rest_after_keyword(line), loc);
    } else if (key == "mtllib") {
      material_libraries(rest_after_keyword(line), loc);
    } else if (key == "l" || key == "p") {
      if (lines_and_points_++ == 0) first_line_or_point_ = loc;
    } else if (kFreeForm.contains(key)) {
      if (free_form_++ == 0) first_free_form_ = loc;
    } else if (!kIgnored.contains(key) && unknown_.insert(std::string(key)).second) {
      model_.warnings.push_back(loc.str() + ": unknown statement " + quote(key) + " ignored");
    }
  }

  void vertex(const FileLoc& loc) {
    if (tokens_.size() < 4) {
      throw InputError(loc,
                       "vertex needs 3 coordinates, got " + std::to_string(tokens_.size() - 1));
    }
    Vec3 p;
    for (int i = 0; i < 3; ++i) {
      const std::optional<double> v = parse_double(tokens_[1 + i]);
      if (!v) {
        throw InputError(loc, "vertex coordinate " + quote(tokens_[1 + i]) + " is not a number");
      }
      if (!std::isfinite(*v)) throw InputError(loc, "vertex has a non-finite coordinate");
      p[i] = *v;
    }
    model_.positions.push_back(p);
  }

  void face(const FileLoc& loc) {
    const std::size_t count = tokens_.size() - 1;
    if (count < 3) {
      throw InputError(loc,
                       "face has " + std::to_string(count) + " vertices; a face needs at least 3");
    }
    ObjPolygon polygon;
    polygon.first = static_cast<std::uint32_t>(model_.polygon_vertices.size());
    polygon.count = static_cast<std::uint32_t>(count);
    polygon.material = current_material(loc);
    polygon.line = loc.line;
    for (std::size_t i = 1; i < tokens_.size(); ++i) {
      model_.polygon_vertices.push_back(vertex_index(tokens_[i], loc));
    }
    model_.polygons.push_back(polygon);
  }

  // Positive indices are checked once the whole file is read (a few writers put faces before
  // vertices); negative ones are relative to the vertices so far.
  std::uint32_t vertex_index(std::string_view token, const FileLoc& loc) const {
    const std::string_view digits = token.substr(0, token.find('/'));
    long long index = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), index);
    if (ec != std::errc() || end != digits.data() + digits.size()) {
      throw InputError(loc, "face vertex " + quote(token) + " is not a vertex index");
    }
    const long long so_far = static_cast<long long>(model_.positions.size());
    if (index == 0) throw InputError(loc, "face refers to vertex 0; OBJ indices start at 1");
    if (index < 0) {
      if (index < -so_far) {  // not -index > so_far: -LLONG_MIN overflows
        throw InputError(loc, "face refers to vertex " + std::to_string(index) + ", but only " +
                                  std::to_string(so_far) + " vertices precede it");
      }
      return static_cast<std::uint32_t>(so_far + index);
    }
    if (index > std::numeric_limits<std::uint32_t>::max()) {
      throw InputError(loc,
                       "face refers to vertex " + std::to_string(index) + ", beyond any model");
    }
    return static_cast<std::uint32_t>(index - 1);
  }

  void check_indices() const {
    const std::size_t n = model_.positions.size();
    for (const ObjPolygon& p : model_.polygons) {
      for (std::uint32_t k = 0; k < p.count; ++k) {
        const std::uint32_t v = model_.polygon_vertices[p.first + k];
        if (v >= n) {
          throw InputError(FileLoc{model_.file, p.line},
                           "face refers to vertex " + std::to_string(v + 1) +
                               ", but the file has only " + std::to_string(n) + " vertices");
        }
      }
    }
  }

  void use_material(const std::string& name, const FileLoc& loc) {
    if (name.empty()) throw InputError(loc, "usemtl without a material name");
    material_name_ = name;
    material_index_.reset();
  }

  // Materials count as used only once a face uses them, so MaterialIds follow first use.
  std::uint32_t current_material(const FileLoc& loc) {
    if (material_index_) return *material_index_;
    auto [it, inserted] = material_ids_.try_emplace(
        material_name_, static_cast<std::uint32_t>(model_.materials.size()));
    if (inserted) {
      model_.materials.push_back(material_name_);
      model_.material_first_use.push_back(loc);
    }
    material_index_ = it->second;
    return it->second;
  }

  // "mtllib a.mtl b.mtl", or one name with blanks in it when that file exists.
  void material_libraries(const std::string& rest, const FileLoc& loc) {
    if (rest.empty()) throw InputError(loc, "mtllib without a file name");
    const std::filesystem::path folder = path_.parent_path();
    std::error_code ec;
    std::vector<std::string> names;
    if (std::filesystem::is_regular_file(folder / rest, ec)) {
      names.push_back(rest);
    } else {
      std::vector<std::string_view> parts;
      split(rest, &parts);
      names.assign(parts.begin(), parts.end());
    }
    for (const std::string& name : names) read_library(folder / name, name, loc);
  }

  void read_library(const std::filesystem::path& file, const std::string& name,
                    const FileLoc& loc) {
    if (!libraries_read_.insert(file.lexically_normal().string()).second) return;
    std::string reason;
    const std::optional<std::string> text = read_text_file(file, &reason);
    if (!text) {
      throw InputError(loc, "cannot read the material library " + quote(name) + " (" +
                                file.string() + "): " + reason);
    }
    MtlParser(file.string(), &model_.library, &model_.warnings).parse(*text);
  }

  void summarise_ignored() {
    if (lines_and_points_ > 0) {
      model_.warnings.push_back(first_line_or_point_.str() + ": " +
                                std::to_string(lines_and_points_) +
                                " line/point elements (l, p) ignored: they have no area");
    }
    if (free_form_ > 0) {
      model_.warnings.push_back(first_free_form_.str() + ": " + std::to_string(free_form_) +
                                " free-form geometry statements ignored: not supported");
    }
  }

  std::filesystem::path path_;
  ObjModel model_;
  std::vector<std::string_view> tokens_;
  std::string material_name_ = kDefaultMaterialName;
  std::optional<std::uint32_t> material_index_;
  std::unordered_map<std::string, std::uint32_t> material_ids_;
  std::set<std::string> libraries_read_;
  std::set<std::string> unknown_;
  int lines_and_points_ = 0;
  FileLoc first_line_or_point_;
  int free_form_ = 0;
  FileLoc first_free_form_;
};

}  // namespace

ObjModel read_obj(const std::filesystem::path& file, std::string_view text) {
  return ObjParser(file).parse(text);
}

}  // namespace ca
