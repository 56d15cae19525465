// Scripts for ca-view (--script FILE): every edit, view and output of the window as a line
// of text, so that sessions can be replayed, batch-rendered and checked in tests. The
// commands are listed in docs/viewer.md ("Scripts"). Two steps: parse_script checks every
// line before any runs (a bad line stops the script with "FILE:LINE: what is wrong"), then
// ScriptRunner runs the checked commands on a ViewerSession.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "viewer/session.h"

namespace ca {

// One checked line of a script: its words (the command first) and where it stands.
struct ScriptCommand {
  std::vector<std::string> words;
  FileLoc loc;
  bool uses_files = false;  // reads or writes a file the line names (screenshot, variant, ...)
};

// Splits a line and checks it: a known command, the number of its arguments, and every
// argument that does not depend on the model or on files (numbers and their ranges, colours,
// sizes, keywords, options). Material and viewpoint names, pixels against the view's size
// and the files are checked when the command runs. nullopt for a blank or comment line;
// InputError "FILE:LINE: what is wrong" otherwise.
std::optional<ScriptCommand> parse_script_line(const std::string& line, const FileLoc& loc);
// Every line of `text` (named `path` in errors), blank and comment lines left out; the first
// bad line is the InputError.
std::vector<ScriptCommand> parse_script(std::string_view text, const std::string& path);

// What differs between running in a window and headless.
struct ScriptHost {
  virtual ~ScriptHost() = default;
  virtual void view_size(int* width, int* height) const = 0;  // the size screenshots use by default
  // The whole window, interface included; InputError where there is no window.
  virtual void window_screenshot(const std::string& path) = 0;
};

class ScriptRunner {
 public:
  // Reads and checks the whole script (parse_script); InputError if it cannot be read or a
  // line is bad, before anything runs.
  ScriptRunner(const std::string& path, ViewerSession& session, ScriptHost& host,
               std::ostream& out);
  // Commands already checked (parse_script).
  ScriptRunner(std::vector<ScriptCommand> commands, ViewerSession& session, ScriptHost& host,
               std::ostream& out);
  // Runs the next command; false once the script is done (or after "quit").
  bool step();
  void run_all() {
    while (step()) {
    }
  }
  bool done() const { return next_ >= commands_.size() || quit_; }
  bool quit_requested() const { return quit_; }

  // One command line, for the tests and the window's console; `loc` names it in errors.
  void run_line(const std::string& line, const FileLoc& loc);

 private:
  void run(const ScriptCommand& command);
  void run_projector(const std::vector<std::string>& words, const FileLoc& loc);
  void run_colour_card(const std::vector<std::string>& words, const FileLoc& loc);
  void image_size(int* width, int* height) const;  // `size` if given, else the host's view
  std::vector<ScriptCommand> commands_;
  std::size_t next_ = 0;
  bool quit_ = false;
  ViewerSession& session_;
  ScriptHost& host_;
  std::ostream& out_;
  int width_ = 0, height_ = 0;  // 0: the host's size
};

// Splits a line into words; "double quotes" keep spaces; # starts a comment.
std::vector<std::string> split_script_line(const std::string& line, const FileLoc& loc);

}  // namespace ca
