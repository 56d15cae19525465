// ca-pathtrace: an independent Monte Carlo reference for a scene (docs/pathtrace.md).
#include <CLI/CLI.hpp>
#include <iostream>

#include "common/error.h"
#include "precompute/pathtrace/request.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Path traces a scene (no patches, no form factors): sensor illuminance, probe luminance "
      "and images, to a target standard error."};
  ca::pathtrace::PathTraceRequest request;
  request.add_flags(app);
  CLI11_PARSE(app, argc, argv);
  try {
    ca::pathtrace::run_pathtrace(request, std::cout, &std::cerr);
    return 0;
  } catch (const ca::InputError& e) {
    std::cerr << "ca-pathtrace: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "ca-pathtrace: error: " << e.what() << "\n";
    return 2;
  }
}
