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

// ---- The projector image (viewer/projector_gpu.h), float ----

enum ProjectorBinding : unsigned {
  kProjCornerOffsets = 0,
  kProjCornerPatches = 1,
  kProjPatchArea = 2,
  kProjDisplay = 3,     // per patch vec4: radiosity without the direct sun, lx
  kProjCorners = 4,     // per patch corner vec4: the smooth values
  kProjPixelPatch = 5,  // per projector pixel: the diffuse patch it lights, or 0xffffffff
  kProjWeights = 6,     // per pixel vec4: barycentric weights of the lit point
  kProjSurface = 7,     // per patch vec4: the design's reflectance, τ
  kProjSunFactor = 8,   // per pixel: cos × visibility × τ towards the sun
  kProjReal = 9,        // per pixel vec4: the real surface's reflectance, full white lx
  kProjDesigned = 10,   // per pixel vec4: the designed radiance, cd/m²
  kProjReach = 11,      // per pixel: max_c designed / reachable (−1: no surface)
  kProjHistogram = 12,  // kProjectorBins counts of reach by bin
  kProjCollected = 13,  // the reaches of one bin
  kProjCounters = 14,   // collected, (unused), too bright, too dark
  kProjResponse = 15,   // a response table: inputs, then the light of r, g, b
  kProjPacked = 16,     // per pixel RGBA8, top row first
  kProjFlags = 17,      // per pixel, top row first: 1 surface, 2 too bright, 4 too dark
};

inline constexpr int kProjectorBins = 4096;  // 64 per octave of the overreach, 2^-32 .. 2^32

// The main() of the area-weighted smooth-corner kernel, shared by the view (viewer/renderer.cpp)
// and the projector: it needs `count`, `invocation()` and the buffers corner_offsets,
// corner_patches, patch_area, display (read) and corners (written) declared before it.
extern const char* const kSmoothCornersMain;
std::string projector_corners();     // per patch corner: the area-weighted smooth value
std::string projector_designed();    // per pixel: designed radiance, overreach, histogram
std::string projector_collect();     // per pixel: the overreaches in one histogram bin
std::string projector_compensate();  // per pixel: the compensated input (docs/projector.md)

}  // namespace ca::shaders
