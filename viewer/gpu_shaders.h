// GLSL 4.50 sources of the evaluation kernels (viewer/gpu_evaluator.cpp), kept apart so
// the C++ reads as the order of passes. `real` is double or float (GpuPrecision).
#pragma once

#include <string>

namespace ca::shaders {

// Storage-buffer binding points shared by all kernels.
enum Binding : unsigned {
  kSkyReceiverRuns = 0,
  kSkyRunBegin = 1,
  kSkyRunMonomial = 2,
  kSkyEntries = 3,
  kTermGroupRuns = 4,
  kTermRunBegin = 5,
  kTermRunMonomial = 6,
  kTermGroupBegin = 7,
  kTerms = 8,
  kTransportOffsets = 9,
  kTransport = 10,
  kMonomialValues = 11,
  kLightValues = 12,
  kNodeMoments = 13,
  kNormals = 14,
  kSkyRunSums = 15,
  kTermRunSums = 16,
  kGroups = 17,
  kPatchMaterial = 18,
  kMaterialReflect = 19,
  kMaterialExitance = 20,
  kPatchArea = 21,
  kSource = 22,
  kNext = 23,
  kPartials = 24,
  kIrradiance = 25,
  kRadiosity = 26,
  kDisplay = 27,
  kGlazingView = 28,
  kDirectSun = 29,
};

inline constexpr unsigned kLocalSize = 64;

// The kernels, each a full program source for the given precision.
std::string sky_runs(bool fp64);   // per receiver: Σ f·max(0, n·M1) and the sun, per sky run
std::string term_runs(bool fp64);  // per group: Σ c·ℓ per term run
std::string combine(bool fp64);    // per receiver: runs × monomials into every group
std::string full_pass(bool fp64);  // per receiver: Σ c·ℓ·μ over every entry, no runs
std::string gather(bool fp64);  // per receiver: Σ_j F·μ(τ)·ρ_j·src_j over its transport row
std::string reduce_decay(bool fp64);  // per workgroup: Σ area·ρ·last and Σ area·ρ·before
std::string finalise(bool fp64);      // per receiver: totals, tail, radiosity, display values

}  // namespace ca::shaders
