// One way out of every tool. Every executable (common/cmd, precompute/cmd, viewer/cmd, the
// bench mains) parses its flags and runs its work through tool_main, so that they all end
// alike:
// - --help prints the help on stdout: exit 0;
// - a bad flag (CLI11 parse error) or bad input (InputError): one line "TOOL: message" on
//   stderr, exit 1;
// - anything else thrown (InternalError from CA_CHECK, std::bad_alloc, a library error):
//   "TOOL: internal error: message" on stderr, exit 2.
// No other exit code leaves a tool (CLI11's own codes, 100-127, are mapped to 1).
#pragma once

#include <functional>
#include <iosfwd>
#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace ca {

inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 1;
inline constexpr int kExitInternal = 2;

// Parses argv into `app`, then runs `body` (which returns kExitOk, kExitBadInput or
// kExitInternal) and maps what it throws as above. `name` starts every message.
int tool_main(const std::string& name, CLI::App& app, int argc, const char* const* argv,
              const std::function<int()>& body, std::ostream& out, std::ostream& err);
int tool_main(const std::string& name, CLI::App& app, int argc, const char* const* argv,
              const std::function<int()>& body);

// The pieces, for tools with their own flow (ca-precompute agrees on failures between MPI
// ranks before it exits). parse_flags returns the exit code when the tool should stop now
// (--help: 0; a parse error: 1, printed on `err` when `print`), nothing when parsing worked.
std::optional<int> parse_flags(const std::string& name, CLI::App& app, int argc,
                               const char* const* argv, std::ostream& out, std::ostream& err,
                               bool print = true);
// Inside a catch block: the message line and the exit code of the exception being handled.
struct ToolFailure {
  int code = kExitInternal;
  std::string message;  // "TOOL: ...", no newline
};
ToolFailure current_failure(const std::string& name);

}  // namespace ca
