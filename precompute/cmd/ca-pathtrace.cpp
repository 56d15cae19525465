// ca-pathtrace: an independent Monte Carlo reference for a scene (docs/pathtrace.md).
#include <CLI/CLI.hpp>
#include <iostream>

#include "common/base/tool_main.h"
#include "precompute/pathtrace/request.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Path traces a scene (no patches, no form factors): sensor illuminance, probe luminance "
      "and images, to a target standard error."};
  ca::pathtrace::PathTraceRequest request;
  request.add_flags(app);
  return ca::tool_main("ca-pathtrace", app, argc, argv, [&] {
    ca::pathtrace::run_pathtrace(request, std::cout, &std::cerr);
    return ca::kExitOk;
  });
}
