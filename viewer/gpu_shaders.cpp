#include "viewer/gpu_shaders.h"

namespace ca::shaders {

namespace {

std::string prelude(bool fp64) {
  std::string s = "#version 450\n";
  s += fp64 ? "#define real double\n#define real3 dvec3\n"
            : "#define real float\n#define real3 vec3\n";
  s += R"(layout(local_size_x = 64) in;
#define LOAD3(b, i) real3(b[3u * (i)], b[3u * (i) + 1u], b[3u * (i) + 2u])
#define STORE3(b, i, v) { b[3u * (i)] = (v).x; b[3u * (i) + 1u] = (v).y; b[3u * (i) + 2u] = (v).z; }
struct SkyEntry { uint node; uint monomial; float fraction; };
struct TermEntry { uint light; uint monomial; float c0; float c1; float c2; };
struct TransportE { uint target; uint glazing; float f0; float f1; float f2; };
uniform uint count;  // receivers (or groups) this dispatch covers
// Dispatches wider than 65535 workgroups spill into y.
uint invocation() { return gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 64u + gl_GlobalInvocationID.x; }
)";
  return s;
}

std::string buffer(unsigned binding, const char* access, const char* decl) {
  return "layout(std430, binding = " + std::to_string(binding) + ") " + access + " buffer B" +
         std::to_string(binding) + " { " + decl + "; };\n";
}

}  // namespace

std::string sky_runs(bool fp64) {
  return prelude(fp64) + buffer(kSkyReceiverRuns, "readonly", "uint sky_receiver_runs[]") +
         buffer(kSkyRunBegin, "readonly", "uint sky_run_begin[]") +
         buffer(kSkyEntries, "readonly", "SkyEntry sky_entries[]") +
         buffer(kNodeMoments, "readonly", "real node_moment[]") +
         buffer(kNormals, "readonly", "real normals[]") +
         buffer(kSkyRunSums, "writeonly", "real sky_run_sum[]") + R"(
uniform real3 sun_direction;
uniform real sun_normal_lx;
uniform uint sun_nodes[16];  // the dome nodes holding the sun, leaf to root
uniform uint sun_node_count;
void main() {
  uint i = invocation();
  if (i >= count) return;
  real3 n = LOAD3(normals, i);
  real sun_cos = dot(n, sun_direction);
  bool lit = sun_normal_lx > real(0) && sun_cos > real(0);
  for (uint r = sky_receiver_runs[i]; r < sky_receiver_runs[i + 1u]; ++r) {
    real sky = real(0), sun = real(0);
    for (uint e = sky_run_begin[r]; e < sky_run_begin[r + 1u]; ++e) {
      SkyEntry x = sky_entries[e];
      // Clamped per entry: a leaf cut by the receiver's horizon must not subtract light.
      sky += real(x.fraction) * max(real(0), dot(n, LOAD3(node_moment, x.node)));
      if (lit)
        for (uint k = 0u; k < sun_node_count; ++k)
          if (sun_nodes[k] == x.node) { sun += real(x.fraction) * sun_normal_lx * sun_cos; break; }
    }
    sky_run_sum[2u * r] = sky;
    sky_run_sum[2u * r + 1u] = sun;
  }
}
)";
}

std::string term_runs(bool fp64) {
  return prelude(fp64) + buffer(kTermGroupRuns, "readonly", "uint term_group_runs[]") +
         buffer(kTermRunBegin, "readonly", "uint term_run_begin[]") +
         buffer(kTerms, "readonly", "TermEntry terms[]") +
         buffer(kLightValues, "readonly", "real light_values[]") +
         buffer(kTermRunSums, "writeonly", "real run_sum[]") + R"(
void main() {
  uint g = invocation();
  if (g >= count) return;
  for (uint r = term_group_runs[g]; r < term_group_runs[g + 1u]; ++r) {
    real3 p = real3(0);
    for (uint t = term_run_begin[r]; t < term_run_begin[r + 1u]; ++t) {
      TermEntry x = terms[t];
      p += real3(x.c0, x.c1, x.c2) * LOAD3(light_values, x.light);
    }
    STORE3(run_sum, r, p);
  }
}
)";
}

std::string combine(bool fp64) {
  return prelude(fp64) + buffer(kSkyReceiverRuns, "readonly", "uint sky_receiver_runs[]") +
         buffer(kSkyRunMonomial, "readonly", "uint sky_run_monomial[]") +
         buffer(kSkyRunSums, "readonly", "real sky_run_sum[]") +
         buffer(kTermGroupRuns, "readonly", "uint term_group_runs[]") +
         buffer(kTermRunMonomial, "readonly", "uint term_run_monomial[]") +
         buffer(kTermRunSums, "readonly", "real run_sum[]") +
         buffer(kMonomialValues, "readonly", "real mono[]") +
         buffer(kGroups, "writeonly", "real groups[]") +
         buffer(kDirectSun, "writeonly", "real direct_sun[]") + R"(
uniform real3 sky_tint;
uniform real3 sun_tint;
uniform uint group_count;    // G = D + 1
uniform uint exact_bounces;  // groups 1..exact come from the transport sweeps
uniform bool with_terms;     // false: direct sky and sun only (terms still streaming)
real3 group_sum(uint g) {
  real3 s = real3(0);
  for (uint r = term_group_runs[g]; r < term_group_runs[g + 1u]; ++r)
    s += LOAD3(run_sum, r) * LOAD3(mono, term_run_monomial[r]);
  return s;
}
void main() {
  uint i = invocation();
  if (i >= count) return;
  real3 h = real3(0), sun = real3(0);
  for (uint r = sky_receiver_runs[i]; r < sky_receiver_runs[i + 1u]; ++r) {
    real3 mu = LOAD3(mono, sky_run_monomial[r]);
    h += sky_run_sum[2u * r] * sky_tint * mu;
    sun += sky_run_sum[2u * r + 1u] * sun_tint * mu;
  }
  h += sun;
  STORE3(direct_sun, i, sun);
  if (with_terms) h += group_sum(i * group_count);
  STORE3(groups, i * group_count, h);
  for (uint d = 1u; d < group_count; ++d) {
    real3 s = with_terms && d > exact_bounces ? group_sum(i * group_count + d) : real3(0);
    STORE3(groups, i * group_count + d, s);
  }
}
)";
}

std::string full_pass(bool fp64) {
  return prelude(fp64) + buffer(kSkyReceiverRuns, "readonly", "uint sky_receiver_runs[]") +
         buffer(kSkyRunBegin, "readonly", "uint sky_run_begin[]") +
         buffer(kSkyEntries, "readonly", "SkyEntry sky_entries[]") +
         buffer(kNodeMoments, "readonly", "real node_moment[]") +
         buffer(kNormals, "readonly", "real normals[]") +
         buffer(kTermGroupBegin, "readonly", "uint term_group_begin[]") +
         buffer(kTerms, "readonly", "TermEntry terms[]") +
         buffer(kLightValues, "readonly", "real light_values[]") +
         buffer(kMonomialValues, "readonly", "real mono[]") +
         buffer(kGroups, "writeonly", "real groups[]") +
         buffer(kDirectSun, "writeonly", "real direct_sun[]") + R"(
uniform real3 sun_direction;
uniform real sun_normal_lx;
uniform uint sun_nodes[16];
uniform uint sun_node_count;
uniform real3 sky_tint;
uniform real3 sun_tint;
uniform uint group_count;
uniform uint exact_bounces;
uniform bool with_terms;
real3 group_sum(uint g) {
  real3 s = real3(0);
  for (uint t = term_group_begin[g]; t < term_group_begin[g + 1u]; ++t) {
    TermEntry x = terms[t];
    s += real3(x.c0, x.c1, x.c2) * LOAD3(light_values, x.light) * LOAD3(mono, x.monomial);
  }
  return s;
}
void main() {
  uint i = invocation();
  if (i >= count) return;
  real3 n = LOAD3(normals, i);
  real sun_cos = dot(n, sun_direction);
  bool lit = sun_normal_lx > real(0) && sun_cos > real(0);
  real3 sky = real3(0), sun = real3(0);
  for (uint e = sky_run_begin[sky_receiver_runs[i]]; e < sky_run_begin[sky_receiver_runs[i + 1u]]; ++e) {
    SkyEntry x = sky_entries[e];
    real3 mu = LOAD3(mono, x.monomial);
    sky += real(x.fraction) * max(real(0), dot(n, LOAD3(node_moment, x.node))) * mu;
    if (lit)
      for (uint k = 0u; k < sun_node_count; ++k)
        if (sun_nodes[k] == x.node) { sun += real(x.fraction) * sun_normal_lx * sun_cos * mu; break; }
  }
  real3 h = sky * sky_tint + sun * sun_tint;
  STORE3(direct_sun, i, sun * sun_tint);
  if (with_terms) h += group_sum(i * group_count);
  STORE3(groups, i * group_count, h);
  for (uint d = 1u; d < group_count; ++d) {
    real3 s = with_terms && d > exact_bounces ? group_sum(i * group_count + d) : real3(0);
    STORE3(groups, i * group_count + d, s);
  }
}
)";
}

std::string gather(bool fp64) {
  return prelude(fp64) + buffer(kTransportOffsets, "readonly", "uint transport_offsets[]") +
         buffer(kTransport, "readonly", "TransportE transport[]") +
         buffer(kMonomialValues, "readonly", "real mono[]") +
         buffer(kPatchMaterial, "readonly", "uint patch_material[]") +
         buffer(kMaterialReflect, "readonly", "real reflect[]") +
         buffer(kSource, "readonly", "real src[]") + buffer(kGroups, "writeonly", "real dst[]") +
         R"(
uniform uint src_stride, src_offset;  // source value of patch j: src[j·stride + offset]
uniform uint dst_stride, dst_offset;
void main() {
  uint i = invocation();
  if (i >= count) return;
  real3 s = real3(0);
  for (uint k = transport_offsets[i]; k < transport_offsets[i + 1u]; ++k) {
    TransportE e = transport[k];
    // Glazing reflects nothing: its `reflect` is 0.
    real3 b = LOAD3(reflect, patch_material[e.target]) * LOAD3(src, e.target * src_stride + src_offset);
    s += real3(e.f0, e.f1, e.f2) * LOAD3(mono, e.glazing) * b;
  }
  STORE3(dst, i * dst_stride + dst_offset, s);
}
)";
}

std::string reduce_decay(bool fp64) {
  return prelude(fp64) + buffer(kGroups, "readonly", "real groups[]") +
         buffer(kNext, "readonly", "real next[]") +
         buffer(kPatchMaterial, "readonly", "uint patch_material[]") +
         buffer(kMaterialReflect, "readonly", "real reflect[]") +
         buffer(kPatchArea, "readonly", "real area[]") +
         buffer(kPartials, "writeonly", "real partials[]") + R"(
uniform uint group_count;
uniform bool use_next;  // the tail sweep ran: last = next, before = S_D
shared real sums[6][64];
void main() {
  uint i = invocation();
  uint l = gl_LocalInvocationID.x;
  real3 last = real3(0), before = real3(0);
  if (i < count) {
    uint g = i * group_count + group_count - 1u;
    last = use_next ? LOAD3(next, i) : LOAD3(groups, g);
    before = use_next ? LOAD3(groups, g) : LOAD3(groups, g - 1u);
    real3 w = area[i] * LOAD3(reflect, patch_material[i]);
    last = w * last;
    before = w * before;
  }
  for (uint c = 0u; c < 3u; ++c) { sums[c][l] = last[c]; sums[3u + c][l] = before[c]; }
  barrier();
  for (uint half_size = 32u; half_size > 0u; half_size >>= 1u) {
    if (l < half_size)
      for (uint k = 0u; k < 6u; ++k) sums[k][l] += sums[k][l + half_size];
    barrier();
  }
  uint wg = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
  if (l == 0u)
    for (uint k = 0u; k < 6u; ++k) partials[6u * wg + k] = sums[k][0];
}
)";
}

std::string finalise(bool fp64) {
  return prelude(fp64) + buffer(kGroups, "readonly", "real groups[]") +
         buffer(kNext, "readonly", "real next[]") +
         buffer(kIrradiance, "writeonly", "real irradiance[]") +
         buffer(kPatchMaterial, "readonly", "uint patch_material[]") +
         buffer(kMaterialReflect, "readonly", "real reflect[]") +
         buffer(kMaterialExitance, "readonly", "real exitance[]") +
         buffer(kRadiosity, "writeonly", "real radiosity[]") +
         buffer(kDisplay, "writeonly", "vec4 display[]") +
         buffer(kGlazingView, "readonly", "float glazing_view[]") +
         buffer(kDirectSun, "readonly", "real direct_sun[]") + R"(
uniform uint group_count;
uniform bool use_next;
uniform bool tail;
uniform real3 q;  // λ² per channel of the tail closure
uniform bool patches;  // radiosity and display values too
void main() {
  uint i = invocation();
  if (i >= count) return;
  uint g0 = i * group_count;
  real3 total = real3(0);
  for (uint d = 0u; d < group_count; ++d) total += LOAD3(groups, g0 + d);
  real3 last = LOAD3(groups, g0 + group_count - 1u);
  real3 before = group_count >= 2u ? LOAD3(groups, g0 + group_count - 2u) : real3(0);
  if (use_next) {
    real3 n = LOAD3(next, i);
    total += n;
    before = last;
    last = n;
  }
  if (tail) total += (last + before) * q / (real3(1) - q);
  STORE3(irradiance, i, total);
  if (patches) {
    uint m = patch_material[i];
    real3 b = LOAD3(reflect, m) * total + LOAD3(exitance, m);
    STORE3(radiosity, i, b);
    real lux = real(0.2126) * total.x + real(0.7152) * total.y + real(0.0722) * total.z;
    // Glazing shows the daylight it lets through (viewer/gpu_evaluator.h); 0 elsewhere.
    vec3 through = vec3(glazing_view[3u * i], glazing_view[3u * i + 1u], glazing_view[3u * i + 2u]);
    // Without the patch-level direct sun: the renderer adds it per pixel.
    real3 sun = LOAD3(direct_sun, i);
    real sun_lux = real(0.2126) * sun.x + real(0.7152) * sun.y + real(0.0722) * sun.z;
    display[i] = vec4(vec3(b - LOAD3(reflect, m) * sun) + through, float(lux - sun_lux));
  }
}
)";
}

// ---- The projector image ----

namespace {

}  // namespace

const char* const kSmoothCornersMain = R"(
void main() {
  uint c = invocation();
  if (c >= count) return;
  vec4 sum = vec4(0.0);
  float w = 0.0;
  for (uint k = corner_offsets[c]; k < corner_offsets[c + 1u]; ++k) {
    uint p = corner_patches[k];
    sum += patch_area[p] * display[p];
    w += patch_area[p];
  }
  corners[c] = w > 0.0 ? sum / w : display[c / 3u];
}
)";

namespace {

std::string projector_prelude() {
  std::string s = "#version 450\nlayout(local_size_x = 64) in;\n";
  s += "const int kBins = " + std::to_string(kProjectorBins) + ";\n";
  s += R"(uniform uint count;
uint invocation() { return gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 64u + gl_GlobalInvocationID.x; }
const float kPi = 3.14159265358979;
const uint kNone = 0xffffffffu;
// The histogram bin of an overreach: 0 for none (0), else 64 per octave about 1.
int bin_of(float r) {
  if (!(r > 0.0)) return 0;
  return clamp(int(floor(log2(r) * 64.0)) + kBins / 2, 1, kBins - 1);
}
)";
  return s;
}

}  // namespace

std::string projector_corners() {
  return projector_prelude() + buffer(kProjCornerOffsets, "readonly", "uint corner_offsets[]") +
         buffer(kProjCornerPatches, "readonly", "uint corner_patches[]") +
         buffer(kProjPatchArea, "readonly", "float patch_area[]") +
         buffer(kProjDisplay, "readonly", "vec4 display[]") +
         buffer(kProjCorners, "writeonly", "vec4 corners[]") + kSmoothCornersMain;
}

std::string projector_designed() {
  return projector_prelude() + buffer(kProjDisplay, "readonly", "vec4 display[]") +
         buffer(kProjCorners, "readonly", "vec4 corners[]") +
         buffer(kProjPixelPatch, "readonly", "uint pixel_patch[]") +
         buffer(kProjWeights, "readonly", "vec4 weights[]") +
         buffer(kProjSurface, "readonly", "vec4 surface[]") +
         buffer(kProjSunFactor, "readonly", "float sun_factor[]") +
         buffer(kProjReal, "readonly", "vec4 real_surface[]") +
         buffer(kProjDesigned, "writeonly", "vec4 designed[]") +
         buffer(kProjReach, "writeonly", "float reach[]") +
         buffer(kProjHistogram, "coherent", "uint histogram[]") + R"(
uniform bool smooth_shading;
uniform vec3 sun_lx;    // the sun's normal illuminance per channel
uniform vec3 white;     // the projector's full white, luminance 1
uniform vec3 ambient;   // lx per channel
uniform bool fit;       // count the overreach into the histogram
uniform uint pixels;
const uint kRun = 8u;   // consecutive pixels per invocation: one histogram add per run of a bin
// Pixel i's designed radiance and overreach (−1: no surface).
float designed_pixel(uint i) {
  uint p = pixel_patch[i];
  if (p == kNone) { reach[i] = -1.0; return -1.0; }
  vec3 l;
  if (smooth_shading) {
    vec3 w = weights[i].xyz;
    l = corners[3u * p].rgb * w.x + corners[3u * p + 1u].rgb * w.y + corners[3u * p + 2u].rgb * w.z;
  } else {
    l = display[p].rgb;
  }
  l = (l + surface[p].rgb * sun_lx * sun_factor[i]) / kPi;
  designed[i] = vec4(l, 0.0);
  vec4 r = real_surface[i];
  vec3 reachable = r.rgb / kPi * (ambient + r.a * white);
  float worst = 0.0;
  for (int c = 0; c < 3; ++c)
    if (reachable[c] > 1e-12) worst = max(worst, l[c] / reachable[c]);
  reach[i] = worst;
  return worst;
}
void main() {
  uint first = invocation() * kRun;
  if (invocation() >= count) return;
  int run_bin = -1;
  uint run = 0u;
  for (uint i = first; i < min(first + kRun, pixels); ++i) {
    float worst = designed_pixel(i);
    if (!fit || worst < 0.0) continue;
    int b = bin_of(worst);
    if (b != run_bin) {
      if (run > 0u) atomicAdd(histogram[run_bin], run);
      run_bin = b;
      run = 0u;
    }
    ++run;
  }
  if (run > 0u) atomicAdd(histogram[run_bin], run);
}
)";
}

std::string projector_collect() {
  return projector_prelude() + buffer(kProjReach, "readonly", "float reach[]") +
         buffer(kProjCollected, "writeonly", "float collected[]") +
         buffer(kProjCounters, "coherent", "uint counters[]") + R"(
uniform int target_bin;
void main() {
  uint i = invocation();
  if (i >= count) return;
  float r = reach[i];
  if (r < 0.0 || bin_of(r) != target_bin) return;
  collected[atomicAdd(counters[0], 1u)] = r;
}
)";
}

std::string projector_compensate() {
  return projector_prelude() + buffer(kProjPixelPatch, "readonly", "uint pixel_patch[]") +
         buffer(kProjReal, "readonly", "vec4 real_surface[]") +
         buffer(kProjDesigned, "readonly", "vec4 designed[]") +
         buffer(kProjResponse, "readonly", "float response[]") +
         buffer(kProjCounters, "coherent", "uint counters[]") +
         buffer(kProjPacked, "writeonly", "uint image_out[]") +
         buffer(kProjFlags, "writeonly", "uint flags[]") + R"(
uniform float scale;
uniform vec3 white;
uniform vec3 ambient;
uniform int rows;      // response table rows; 0: the gamma curve
uniform float gamma, black_level;
uniform vec3 black;    // the light at input 0 per channel (the curve's or the table's)
const float kTiny = 1e-12;
const float kSlack = 1e-6;  // float's round-off of the inversion (the CPU's double: 1e-9)
// ProjectorResponse::input_for (viewer/projector_compensation.h).
float input_for(int c, float light) {
  if (rows == 0) {
    float f = clamp((light - black_level) / (1.0 - black_level), 0.0, 1.0);
    return pow(f, 1.0 / gamma);
  }
  int o = rows * (c + 1);
  if (light <= response[o]) return 0.0;
  if (light >= 1.0) return 1.0;
  int k = 1;
  while (response[o + k] < light) ++k;
  float t = (light - response[o + k - 1]) / (response[o + k] - response[o + k - 1]);
  return response[k - 1] + t * (response[k] - response[k - 1]);
}
uint byte_of(float v) { return uint(floor(clamp(v, 0.0, 1.0) * 255.0 + 0.5)); }
// Pixel i's input into the image, its flags returned: 1 surface, 2 too bright, 4 too dark.
uint compensate_pixel(uint i) {
  uint p = pixel_patch[i];
  if (p == kNone) {
    image_out[i] = 0xff000000u;
    return 0u;
  }
  vec4 r = real_surface[i];
  vec3 rho = r.rgb, target = designed[i].rgb * scale;
  vec3 reachable = rho / kPi * (ambient + r.a * white);
  // Too bright: dim the whole colour until its most demanding channel is reachable (the
  // channels that reach nothing left out). Branch-free: one invocation per SIMD lane.
  vec3 reaches = vec3(greaterThan(reachable, vec3(kTiny)));
  vec3 ratio = reaches * target / max(reachable, vec3(1e-30));
  float worst = max(ratio.r, max(ratio.g, ratio.b));
  float dim = worst > 1.0 + kSlack ? 1.0 / worst : 1.0;
  vec3 want = target * dim;
  vec3 gain = rho / kPi * r.a * white, ambient_light = rho / kPi * ambient;
  vec3 fixed_channel = vec3(lessThanEqual(gain, vec3(kTiny)));  // the projector can't change it
  vec3 light = (want - ambient_light) / max(gain, vec3(1e-30));
  vec3 lit = vec3(1.0) - fixed_channel;
  bool bright = dim < 1.0 ||
                any(greaterThan(fixed_channel * (want - ambient_light * (1.0 + kSlack) - kTiny), vec3(0.0)));
  bool dark = any(greaterThan(fixed_channel * (ambient_light * (1.0 - kSlack) - kTiny - want), vec3(0.0))) ||
              any(greaterThan(lit * (black - kSlack * max(vec3(1.0), abs(black)) - light), vec3(0.0)));
  vec3 capped = min(light, vec3(1.0)), signal;
  if (rows == 0)
    signal = pow(clamp((capped - black_level) / (1.0 - black_level), 0.0, 1.0), vec3(1.0 / gamma));
  else
    signal = vec3(input_for(0, capped.r), input_for(1, capped.g), input_for(2, capped.b));
  signal *= lit;
  image_out[i] = byte_of(signal.r) | (byte_of(signal.g) << 8) | (byte_of(signal.b) << 16) | 0xff000000u;
  return 1u | (bright ? 2u : 0u) | (dark ? 4u : 0u);
}
// Counted only where clipped (a few per cent of the pixels): few atomic operations.
void main() {
  uint i = invocation();
  if (i >= count) return;
  uint f = compensate_pixel(i);
  flags[i] = f;
  if ((f & 2u) != 0u) atomicAdd(counters[2], 1u);
  if ((f & 4u) != 0u) atomicAdd(counters[3], 1u);
}
)";
}

}  // namespace ca::shaders
