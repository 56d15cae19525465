// Scripts for ca-view (--script FILE): every edit, view and output of the window as a line
// of text, so that sessions can be replayed, batch-rendered and checked in tests. The
// commands are listed in docs/viewer.md ("Scripts"); a bad line stops the script with
// "FILE:LINE: what is wrong".
#pragma once

#include <functional>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "viewer/session.h"

namespace ca {

// What differs between running in a window and headless.
struct ScriptHost {
  virtual ~ScriptHost() = default;
  virtual void view_size(int* width, int* height) const = 0;  // the size screenshots use by default
  // The whole window, interface included; InputError where there is no window.
  virtual void window_screenshot(const std::string& path) = 0;
};

class ScriptRunner {
 public:
  // Reads the whole script; InputError if it cannot be read.
  ScriptRunner(const std::string& path, ViewerSession& session, ScriptHost& host,
               std::ostream& out);
  // Runs the next command; false once the script is done (or after "quit").
  bool step();
  void run_all() {
    while (step()) {
    }
  }
  bool done() const { return next_ >= lines_.size() || quit_; }
  bool quit_requested() const { return quit_; }

  // One command line, for the tests and the window's console; `loc` names it in errors.
  void run_line(const std::string& line, const FileLoc& loc);

 private:
  void run_projector(const std::vector<std::string>& words, const FileLoc& loc);
  void run_colour_card(const std::vector<std::string>& words, const FileLoc& loc);
  void image_size(int* width, int* height) const;  // `size` if given, else the host's view
  std::string path_;
  std::vector<std::string> lines_;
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
