#include "common/base/tool_main.h"

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <new>

#include "common/base/error.h"

namespace ca {

namespace {

// A message without the trailing line breaks some libraries add; the caller ends the line.
std::string trimmed(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

}  // namespace

std::optional<int> parse_flags(const std::string& name, CLI::App& app, int argc,
                               const char* const* argv, std::ostream& out, std::ostream& err,
                               bool print) {
  try {
    app.parse(argc, argv);
    return std::nullopt;
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    if (print) app.exit(e, out, err);
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    if (print) err << name << ": " << trimmed(e.what()) << " (see " << name << " --help)\n";
    return kExitBadInput;
  }
}

ToolFailure current_failure(const std::string& name) {
  try {
    throw;
  } catch (const InputError& e) {
    return {kExitBadInput, name + ": " + trimmed(e.what())};
  } catch (const CLI::ParseError& e) {  // a flag checked after parsing
    return {kExitBadInput, name + ": " + trimmed(e.what())};
  } catch (const std::bad_alloc&) {
    return {kExitInternal, name + ": internal error: out of memory"};
  } catch (const std::exception& e) {
    return {kExitInternal, name + ": internal error: " + trimmed(e.what())};
  } catch (...) {
    return {kExitInternal, name + ": internal error: unknown exception"};
  }
}

int tool_main(const std::string& name, CLI::App& app, int argc, const char* const* argv,
              const std::function<int()>& body, std::ostream& out, std::ostream& err) {
  if (const std::optional<int> stop = parse_flags(name, app, argc, argv, out, err)) return *stop;
  try {
    const int code = body();
    CA_CHECK(code == kExitOk || code == kExitBadInput || code == kExitInternal);
    return code;
  } catch (...) {
    const ToolFailure failure = current_failure(name);
    err << failure.message << "\n" << std::flush;
    return failure.code;
  }
}

int tool_main(const std::string& name, CLI::App& app, int argc, const char* const* argv,
              const std::function<int()>& body) {
  return tool_main(name, app, argc, argv, body, std::cout, std::cerr);
}

}  // namespace ca
