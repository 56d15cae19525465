#include "viewer/renderer.h"

#include <stb/stb_easy_font.h>
#include <stb/stb_image_write.h>

#include <cmath>
#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>
#include <memory>

#include "common/base/error.h"
#include "common/light/cie_sky.h"
#include "viewer/gpu_shaders.h"
#include "viewer/smooth_corners.h"

namespace ca {

namespace {

constexpr unsigned kLocal = 64;
constexpr float kOutsideAlpha = -2;
constexpr double kSunDiscDiameterDeg =
    0.533;  // the sun's apparent diameter (as ca-pathtrace's)  // the radiance target's alpha of
            // sky, sun and ground pixels

std::string smooth_shader() {
  return std::string(R"(#version 450
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer B0 { uint corner_offsets[]; };
layout(std430, binding = 1) readonly buffer B1 { uint corner_patches[]; };
layout(std430, binding = 2) readonly buffer B2 { float patch_area[]; };
layout(std430, binding = 3) readonly buffer B3 { vec4 display[]; };
layout(std430, binding = 4) writeonly buffer B4 { vec4 corners[]; };
uniform uint count;
uint invocation() { return gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 64u + gl_GlobalInvocationID.x; }
)") +
         shaders::kSmoothCornersMain;
}

const char* kPatchVertex = R"(#version 450
layout(std430, binding = 0) readonly buffer B0 { float positions[]; };
layout(std430, binding = 1) readonly buffer B1 { uint triangles[]; };
layout(std430, binding = 2) readonly buffer B2 { vec4 values[]; };
layout(std430, binding = 3) readonly buffer B3 { float layout_positions[]; };  // 3 corners per patch
layout(std430, binding = 4) readonly buffer B4 { uint two_sided[]; };  // per patch: glazing
layout(std430, binding = 6) readonly buffer B6 { float normals[]; };
uniform mat4 view_projection;
uniform bool per_corner;
uniform bool use_layout;
uniform int kinds;  // 1: the opaque patches; 2: the glazing
uniform bool sun_on;
uniform vec3 sun_direction;
uniform mat4 sun_vp;        // origin-relative world → the sun's clip space
uniform float sun_texel;    // world size of a shadow-map texel
uniform float sun_depth_per_metre;
out vec4 value;
out vec3 sun_coord;  // the point on the model's own geometry (also under a layout) in the sun's map
flat out float sun_cos;  // 0: the sun does not reach the patch's front
flat out uint patch_id;
void main() {
  uint p = uint(gl_VertexID) / 3u, k = uint(gl_VertexID) % 3u;
  uint v = triangles[3u * p + k];
  vec3 world = vec3(positions[3u * v], positions[3u * v + 1u], positions[3u * v + 2u]);
  vec3 x = use_layout ? vec3(layout_positions[9u * p + 3u * k], layout_positions[9u * p + 3u * k + 1u], layout_positions[9u * p + 3u * k + 2u])
                      : world;
  bool glazing = two_sided[p] != 0u;
  gl_Position = glazing == (kinds == 2) ? view_projection * vec4(x, 1.0)
                                        : vec4(2.0, 2.0, 2.0, 1.0);  // outside the clip volume
  value = per_corner ? values[3u * p + k] : values[p];
  patch_id = p;
  vec3 n = vec3(normals[3u * p], normals[3u * p + 1u], normals[3u * p + 2u]);
  float c = dot(n, sun_direction);
  sun_cos = sun_on && !glazing && c > 0.0 ? c : 0.0;
  // Offset 1.5 texels along the normal, and a slope-scaled bias in depth (the map is
  // orthographic: these coordinates are affine in the position, so interpolating them is exact).
  vec4 q = sun_vp * vec4(world + n * (1.5 * sun_texel), 1.0);
  float bias = 0.5 * sun_texel * sqrt(max(0.0, 1.0 - c * c)) / max(c, 0.05);
  sun_coord = q.xyz / q.w * 0.5 + 0.5 - vec3(0.0, 0.0, bias * sun_depth_per_metre);
}
)";

// Radiance (cd/m² per channel) = radiosity / π; alpha carries the illuminance. The display
// values come without the direct sun; it is added here per pixel: the sun's normal
// illuminance × cos × visibility from the shadow map (2×2 percentage-closer filtering by the
// depth comparison of a linear shadow sampler) × the transmittance of the panes between the
// point and the sun (the glazing map), times the patch's reflectance. With `window`, glazing
// writes its transmittance instead (the renderer multiplies what lies behind by it) and its
// illuminance.
const char* kPatchFragment = R"(#version 450
layout(std430, binding = 4) readonly buffer B4 { uint two_sided[]; };  // per patch: glazing
layout(std430, binding = 5) readonly buffer B5 { vec4 surface[]; };    // ρ rgb, τ
uniform vec3 sun_lx;                 // normal illuminance per channel
uniform sampler2DShadow sun_depth;   // nearest opaque surface, window depth 0..1
uniform sampler2D sun_tau;           // product of the transmittances of the panes in front of it
uniform sampler2D sun_pane;          // nearest pane's depth (1: none)
uniform bool window;
in vec4 value;
in vec3 sun_coord;
flat in float sun_cos;
flat in uint patch_id;
layout(location = 0) out vec4 hdr;
layout(location = 1) out uint id;
const vec3 kLuminance = vec3(0.2126, 0.7152, 0.0722);
void main() {
  vec3 radiosity = value.rgb;
  float lux = value.a;
  id = patch_id;
  if (window && two_sided[patch_id] != 0u) {
    hdr = vec4(vec3(surface[patch_id].a), lux);
    return;
  }
  if (sun_cos > 0.0) {
    float lit = texture(sun_depth, sun_coord);
    if (lit > 0.0) {
      ivec2 size = textureSize(sun_pane, 0);
      ivec2 t = clamp(ivec2(sun_coord.xy * vec2(size)), ivec2(0), size - 1);
      float tau = sun_coord.z > texelFetch(sun_pane, t, 0).r ? texelFetch(sun_tau, t, 0).r : 1.0;
      vec3 e = sun_lx * (sun_cos * lit * tau);
      radiosity += surface[patch_id].rgb * e;
      lux += dot(e, kLuminance);
    }
  }
  hdr = vec4(radiosity / 3.14159265358979, lux);
}
)";

// The direct sun's factor alone, for outputs that combine it with the design themselves (the
// projector, viewer/projector_gpu.h): cos × shadow-map visibility × the panes' transmittance
// towards the sun, the same terms as kPatchFragment, into the radiance target's red channel.
const char* kSunFactorFragment = R"(#version 450
uniform sampler2DShadow sun_depth;
uniform sampler2D sun_tau;
uniform sampler2D sun_pane;
in vec4 value;
in vec3 sun_coord;
flat in float sun_cos;
flat in uint patch_id;
layout(location = 0) out vec4 hdr;
layout(location = 1) out uint id;
void main() {
  id = patch_id;
  float f = 0.0;
  if (sun_cos > 0.0) {
    float lit = texture(sun_depth, sun_coord);
    if (lit > 0.0) {
      ivec2 size = textureSize(sun_pane, 0);
      ivec2 t = clamp(ivec2(sun_coord.xy * vec2(size)), ivec2(0), size - 1);
      float tau = sun_coord.z > texelFetch(sun_pane, t, 0).r ? texelFetch(sun_tau, t, 0).r : 1.0;
      f = sun_cos * lit * tau;
    }
  }
  hdr = vec4(f, 0.0, 0.0, 0.0);
}
)";

// The sun's view: opaque patches into the depth map; glazing (depth-tested against it, no
// depth write) multiplies the transmittance target and keeps its nearest depth (GL_MIN).
const char* kSunVertex = R"(#version 450
layout(std430, binding = 0) readonly buffer B0 { float positions[]; };
layout(std430, binding = 1) readonly buffer B1 { uint triangles[]; };
layout(std430, binding = 4) readonly buffer B4 { uint two_sided[]; };
uniform mat4 sun_vp;
uniform bool glazing_pass;
flat out uint patch_id;
void main() {
  uint p = uint(gl_VertexID) / 3u, k = uint(gl_VertexID) % 3u;
  uint v = triangles[3u * p + k];
  bool glazing = two_sided[p] != 0u;
  gl_Position = glazing == glazing_pass ? sun_vp * vec4(positions[3u * v], positions[3u * v + 1u], positions[3u * v + 2u], 1.0)
                                        : vec4(2.0, 2.0, 2.0, 1.0);  // outside the clip volume
  patch_id = p;
}
)";

const char* kDepthOnlyFragment = R"(#version 450
void main() {}
)";

const char* kSunFragment = R"(#version 450
layout(std430, binding = 5) readonly buffer B5 { vec4 surface[]; };
flat in uint patch_id;
layout(location = 0) out vec4 tau;
layout(location = 1) out vec4 pane_depth;
void main() {
  tau = vec4(surface[patch_id].a);
  pane_depth = vec4(gl_FragCoord.z);
}
)";

const char* kFullScreenVertex = R"(#version 450
uniform float depth;  // clip z
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
  gl_Position = vec4(p * 2.0 - 1.0, depth, 1.0);
}
)";

// What a perspective view sees where no surface is (drawn at the far plane, where the depth is
// still clear): the CIE general sky above the horizon (common/light/cie_sky.h, the luminance of
// the pixel's own direction), the uniform ground below it, and the sun's disc of 0.533° with
// radiance E_sun,n / Ω. Alpha -2 marks these pixels as the outside.
const char* kOutsideFragment = R"(#version 450
uniform mat4 pixel_to_world;  // inverse view-projection (origin-relative world)
uniform vec3 eye;             // origin-relative
uniform vec2 size;
uniform bool sky_on;
uniform float sky_a, sky_b, sky_c, sky_d, sky_e;  // CIE S 011 Table 1
uniform float sky_scale;      // L_z / (f(Z_s) φ(0)), cd/m²
uniform vec3 sky_tint;
uniform vec3 ground;          // cd/m² per channel
uniform vec3 sun_direction;
uniform vec3 sun_radiance;    // cd/m² per channel in the disc; 0: no sun
uniform float sun_chord;      // 2 sin(angular radius / 2): the disc's |d − s|
layout(location = 0) out vec4 hdr;
layout(location = 1) out uint id;
const float kPi = 3.14159265358979;
void main() {
  vec2 ndc = gl_FragCoord.xy / size * 2.0 - 1.0;
  vec4 far_point = pixel_to_world * vec4(ndc, 1.0, 1.0);
  vec3 d = normalize(far_point.xyz / far_point.w - eye);
  vec3 l = vec3(0.0);
  if (d.z < 0.0) {
    l = ground;
  } else if (sky_on) {
    float chi = acos(clamp(dot(d, sun_direction), -1.0, 1.0));
    float gradation = 1.0 + sky_a * exp(sky_b / max(d.z, 1e-6));
    float indicatrix = 1.0 + sky_c * (exp(sky_d * chi) - exp(sky_d * kPi / 2.0)) + sky_e * dot(d, sun_direction) * dot(d, sun_direction);
    l = sky_tint * (sky_scale * gradation * indicatrix);
  }
  if (length(d - sun_direction) <= sun_chord) l += sun_radiance;
  hdr = vec4(l, -2.0);
  id = 0xffffffffu;
}
)";

// The formulas of viewer/tone_map.h and viewer/display_model.h.
const char* kDisplayFragment = R"(#version 450
uniform sampler2D hdr;
uniform int quantity;      // 0 colour, 1 false luminance, 2 false illuminance
uniform float k;           // exposure scale (photographic)
const int kCurvePoints = 64;
uniform bool perceived;    // the perceived display model (viewer/display_model.h)
uniform mat3 adaptation;   // CAT16 to D65, on linear sRGB
uniform float curve[kCurvePoints];  // log10 display fraction over log_lo .. log_hi (log10 cd/m2)
uniform float log_lo, log_hi;
uniform float lo, hi;      // false-colour scale
uniform vec4 legend;       // x0, y0, x1, y1 in window pixels (origin bottom left); x1 < x0: none
out vec4 colour;
const vec3 kLuminance = vec3(0.2126, 0.7152, 0.0722);
vec3 encode(vec3 c) {
  return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}
vec3 ramp(float t) {
  const vec3 stops[5] = vec3[5](vec3(0, 0, 1), vec3(0, 1, 1), vec3(0, 1, 0), vec3(1, 1, 0), vec3(1, 0, 0));
  float x = clamp(t, 0.0, 1.0) * 4.0;
  int i = min(3, int(x));
  return mix(stops[i], stops[i + 1], x - float(i));
}
float scale(float v) { return v > 0.0 ? log(v / lo) / log(hi / lo) : 0.0; }
void main() {
  vec2 p = gl_FragCoord.xy;
  if (legend.z > legend.x && p.x >= legend.x && p.x < legend.z && p.y >= legend.y && p.y < legend.w) {
    bool border = p.x < legend.x + 1.0 || p.x >= legend.z - 1.0 || p.y < legend.y + 1.0 || p.y >= legend.w - 1.0;
    colour = vec4(border ? vec3(0.0) : encode(ramp((p.y - legend.y) / (legend.w - legend.y))), 1.0);
    return;
  }
  vec4 v = texelFetch(hdr, ivec2(p), 0);
  bool outside = v.a < -1.5;  // sky, sun or ground: a radiance without an illuminance
  if ((v.a < 0.0 && !outside) || (outside && quantity == 2)) {
    colour = vec4(0.2, 0.2, 0.22, 1.0);  // background
    return;
  }
  if (quantity == 0 && perceived) {
    vec3 c = adaptation * max(v.rgb, vec3(0.0));
    float y = dot(c, kLuminance);
    if (!(y > 0.0)) { colour = vec4(0.0, 0.0, 0.0, 1.0); return; }
    float x = log(max(y, 1e-4)) / log(10.0);
    float t = (x - log_lo) / (log_hi - log_lo) * float(kCurvePoints - 1);
    float d;
    if (t <= 0.0) d = curve[0] + (x - log_lo);
    else if (t >= float(kCurvePoints - 1)) d = curve[kCurvePoints - 1];
    else {
      int i = int(t);
      d = mix(curve[i], curve[i + 1], t - float(i));
    }
    vec3 shown = c * (pow(10.0, d) / y);
    shown /= max(1.0, max(shown.r, max(shown.g, shown.b)));  // out of gamut: darker, same hue
    colour = vec4(encode(clamp(shown, 0.0, 1.0)), 1.0);
  } else if (quantity == 0) {
    vec3 c = k * max(v.rgb, vec3(0.0));
    float y = dot(c, kLuminance);
    vec3 m = y > 0.0 ? c / (1.0 + y) : vec3(0.0);
    colour = vec4(encode(clamp(m, 0.0, 1.0)), 1.0);
  } else {
    float q = quantity == 1 ? dot(v.rgb, kLuminance) : v.a;
    colour = vec4(encode(ramp(scale(q))), 1.0);
  }
}
)";

const char* kTextVertex = R"(#version 450
layout(location = 0) in vec2 position;  // pixels, origin top left
layout(location = 1) in vec4 tint;
uniform vec2 size;
out vec4 c;
void main() {
  gl_Position = vec4(position.x / size.x * 2.0 - 1.0, 1.0 - position.y / size.y * 2.0, 0.0, 1.0);
  c = tint;
}
)";

const char* kTextFragment = R"(#version 450
in vec4 c;
out vec4 colour;
void main() { colour = c; }
)";

std::string label(double v, const char* unit) {
  char text[64];
  std::snprintf(text, sizeof text, v >= 1 ? "%.0f %s" : "%.2g %s", v, unit);
  return text;
}

}  // namespace

DisplayQuantity parse_display_quantity(const std::string& name) {
  if (name == "colour") return DisplayQuantity::Colour;
  if (name == "luminance") return DisplayQuantity::FalseLuminance;
  if (name == "illuminance") return DisplayQuantity::FalseIlluminance;
  throw InputError("--false-colour: \"" + name + "\" is not one of colour, luminance, illuminance");
}

struct Renderer::Impl {
  const Model& tables;
  const DisplaySource& evaluator;
  Vec3 origin;
  std::uint32_t patches = 0;
  gl::Buffer positions, triangles, corner_offsets, corner_patches, areas, corners;
  gl::Buffer layout_positions{16};  // empty: the model's own geometry
  gl::Buffer two_sided;
  std::vector<std::uint32_t> glazing;  // per patch: 1 for glazing
  bool use_layout = false;
  bool window_drawn = false;  // the last draw showed the outside through the glazing
  gl::Program smooth, patch_program, display_program, text_program, sun_program, outside_program;
  gl::Program sun_depth_program;  // the sun's opaque pass: depth only
  gl::Program sun_factor_program;  // sun_factors(): the direct sun's factor per pixel
  gl::Buffer normals;
  // The sun's view (viewer/renderer.h): made on first use.
  static constexpr int kSunMapSize = 768;
  std::unique_ptr<gl::Texture2D> sun_depth, sun_tau, sun_pane;
  std::unique_ptr<gl::Framebuffer> sun_opaque_fbo, sun_glazing_fbo;
  double radius = 1;  // of the model's bounding sphere about the origin
  gl::VertexArray empty_vao, text_vao;
  // The targets of the last draw, kept while the size stays.
  int target_width = 0, target_height = 0;
  std::unique_ptr<gl::Texture2D> hdr, ids, depth, ldr;
  std::unique_ptr<gl::Framebuffer> scene_fbo, display_fbo;
  const GridOverlay* grid_overlay = nullptr;
  std::unique_ptr<GridOverlayPass> grid_pass;  // made on first use

  void ensure_targets(int w, int h) {
    if (w == target_width && h == target_height && ldr) return;
    hdr = std::make_unique<gl::Texture2D>(GL_RGBA32F, w, h);
    ids = std::make_unique<gl::Texture2D>(GL_R32UI, w, h);
    depth = std::make_unique<gl::Texture2D>(GL_DEPTH_COMPONENT32F, w, h);
    ldr = std::make_unique<gl::Texture2D>(GL_RGBA8, w, h);
    scene_fbo = std::make_unique<gl::Framebuffer>();
    scene_fbo->attach(GL_COLOR_ATTACHMENT0, *hdr);
    scene_fbo->attach(GL_COLOR_ATTACHMENT1, *ids);
    scene_fbo->attach(GL_DEPTH_ATTACHMENT, *depth);
    const GLenum draw_buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    CA_GL(glNamedFramebufferDrawBuffers(scene_fbo->id(), 2, draw_buffers));
    scene_fbo->check_complete();
    display_fbo = std::make_unique<gl::Framebuffer>();
    display_fbo->attach(GL_COLOR_ATTACHMENT0, *ldr);
    display_fbo->attach(GL_DEPTH_ATTACHMENT, *depth);  // the grid planes' depth test
    display_fbo->check_complete();
    target_width = w;
    target_height = h;
  }

  // The scene pass's start: targets of this size bound and cleared (no patch, far depth), depth
  // test on, back faces culled (patches are counter-clockwise seen from their front).
  void begin_scene_pass(int w, int h) {
    ensure_targets(w, h);
    CA_GL(glBindFramebuffer(GL_FRAMEBUFFER, scene_fbo->id()));
    CA_GL(glViewport(0, 0, w, h));
    const float background[4] = {0, 0, 0, -1};
    const GLuint no_patch[4] = {RenderInfo::kNoPatch, 0, 0, 0};
    const float far_depth = 1;
    CA_GL(glClearNamedFramebufferfv(scene_fbo->id(), GL_COLOR, 0, background));
    CA_GL(glClearNamedFramebufferuiv(scene_fbo->id(), GL_COLOR, 1, no_patch));
    CA_GL(glClearNamedFramebufferfv(scene_fbo->id(), GL_DEPTH, 0, &far_depth));
    CA_GL(glEnable(GL_DEPTH_TEST));
    CA_GL(glDepthFunc(GL_LESS));
    CA_GL(glFrontFace(GL_CCW));
    CA_GL(glCullFace(GL_BACK));
  }

  Impl(const Model& t, const DisplaySource& e) : tables(t), evaluator(e) {
    patches = static_cast<std::uint32_t>(t.patch_count());
    Vec3 lo(1e300), hi(-1e300);
    for (const Vec3& v : t.vertices) {
      lo = glm::min(lo, v);
      hi = glm::max(hi, v);
    }
    origin = t.vertices.empty() ? Vec3(0) : (lo + hi) * 0.5;
    std::vector<float> pos;
    for (const Vec3& v : t.vertices)
      for (int k = 0; k < 3; ++k) pos.push_back(static_cast<float>(v[k] - origin[k]));
    positions = gl::Buffer(pos.size() * 4, pos.data());
    std::vector<std::uint32_t> tri;
    for (const auto& p : t.patch_vertices) tri.insert(tri.end(), p.begin(), p.end());
    triangles = gl::Buffer(tri.size() * 4, tri.data());
    const SmoothCorners around = ca::smooth_corners(t);
    corner_offsets = gl::Buffer(around.offsets.size() * 4, around.offsets.data());
    corner_patches = gl::Buffer(std::max<std::size_t>(4, around.patches.size() * 4),
                                around.patches.empty() ? nullptr : around.patches.data());
    glazing.assign(std::max<std::size_t>(1, patches), 0);
    for (std::size_t p = 0; p < patches; ++p)
      glazing[p] = t.materials[t.patch_material[p]].kind == MaterialKind::Glazing ? 1 : 0;
    two_sided = gl::Buffer(glazing.size() * 4, glazing.data());
    std::vector<float> a(t.patch_area.begin(), t.patch_area.end());
    areas = gl::Buffer(a.size() * 4, a.data());
    corners = gl::Buffer(std::size_t{3} * patches * 16);
    smooth = gl::Program::compute(smooth_shader());
    patch_program = gl::Program::graphics(kPatchVertex, kPatchFragment);
    display_program = gl::Program::graphics(kFullScreenVertex, kDisplayFragment);
    text_program = gl::Program::graphics(kTextVertex, kTextFragment);
    sun_program = gl::Program::graphics(kSunVertex, kSunFragment);
    sun_depth_program = gl::Program::graphics(kSunVertex, kDepthOnlyFragment);
    sun_factor_program = gl::Program::graphics(kPatchVertex, kSunFactorFragment);
    outside_program = gl::Program::graphics(kFullScreenVertex, kOutsideFragment);
    std::vector<float> nv;
    for (const Vec3& n : t.patch_normal)
      for (int k = 0; k < 3; ++k) nv.push_back(static_cast<float>(n[k]));
    normals =
        gl::Buffer(std::max<std::size_t>(16, nv.size() * 4), nv.empty() ? nullptr : nv.data());
    radius = t.vertices.empty() ? 1.0 : std::max(1e-3, 0.5 * glm::length(hi - lo));
  }

  // The sun's orthographic view of the model's bounding sphere: clip from origin-relative world.
  glm::dmat4 sun_view_projection(const Vec3& towards_sun) const {
    const Vec3 up = std::abs(towards_sun.z) < 0.99 ? Vec3(0, 0, 1) : Vec3(0, 1, 0);
    const glm::dmat4 view = glm::lookAt(towards_sun * (2 * radius), Vec3(0), up);
    return glm::ortho(-radius, radius, -radius, radius, 0.5 * radius, 3.5 * radius) * view;
  }

  // The maps are redrawn only when the sun moves or a pane's transmittance changes.
  Vec3 maps_sun{0, 0, 0};
  std::vector<float> maps_tau;
  void update_sun_maps(const Vec3& direction, const glm::mat4& sun_vp) {
    std::vector<float> surface(4 * std::size_t{patches}), tau(patches);
    if (patches > 0) evaluator.patch_surface().download(0, surface.size() * 4, surface.data());
    for (std::size_t p = 0; p < patches; ++p) tau[p] = surface[4 * p + 3];
    if (sun_depth && direction == maps_sun && tau == maps_tau) return;
    draw_sun_maps(sun_vp);
    maps_sun = direction;
    maps_tau = std::move(tau);
  }

  // Depth of the nearest opaque surface, and the glazing in front of it, from the sun.
  void draw_sun_maps(const glm::mat4& sun_vp) {
    if (!sun_depth) {
      const int n = kSunMapSize;
      sun_depth = std::make_unique<gl::Texture2D>(GL_DEPTH_COMPONENT32F, n, n);
      // Sampled as a shadow map: the comparison with the reference depth, then bilinear
      // weights of the four nearest results (2×2 percentage-closer filtering).
      CA_GL(
          glTextureParameteri(sun_depth->id(), GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE));
      CA_GL(glTextureParameteri(sun_depth->id(), GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL));
      CA_GL(glTextureParameteri(sun_depth->id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR));
      CA_GL(glTextureParameteri(sun_depth->id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR));
      CA_GL(glTextureParameteri(sun_depth->id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE));
      CA_GL(glTextureParameteri(sun_depth->id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE));
      sun_tau = std::make_unique<gl::Texture2D>(GL_R32F, n, n);
      sun_pane = std::make_unique<gl::Texture2D>(GL_R32F, n, n);
      sun_opaque_fbo = std::make_unique<gl::Framebuffer>();
      sun_opaque_fbo->attach(GL_DEPTH_ATTACHMENT, *sun_depth);
      CA_GL(glNamedFramebufferDrawBuffer(sun_opaque_fbo->id(), GL_NONE));
      sun_opaque_fbo->check_complete();
      sun_glazing_fbo = std::make_unique<gl::Framebuffer>();
      sun_glazing_fbo->attach(GL_COLOR_ATTACHMENT0, *sun_tau);
      sun_glazing_fbo->attach(GL_COLOR_ATTACHMENT1, *sun_pane);
      sun_glazing_fbo->attach(GL_DEPTH_ATTACHMENT, *sun_depth);
      const GLenum buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
      CA_GL(glNamedFramebufferDrawBuffers(sun_glazing_fbo->id(), 2, buffers));
      sun_glazing_fbo->check_complete();
    }
    positions.bind_storage(0);
    triangles.bind_storage(1);
    two_sided.bind_storage(4);
    evaluator.patch_surface().bind_storage(5);
    for (const gl::Program* p : {&sun_depth_program, &sun_program})
      CA_GL(glProgramUniformMatrix4fv(p->id(), p->uniform("sun_vp"), 1, GL_FALSE, &sun_vp[0][0]));
    CA_GL(glBindVertexArray(empty_vao.id()));
    CA_GL(glViewport(0, 0, kSunMapSize, kSunMapSize));
    CA_GL(glDisable(GL_CULL_FACE));
    CA_GL(glEnable(GL_DEPTH_TEST));
    // Opaque: depth only.
    const float far_depth = 1, one[4] = {1, 1, 1, 1};
    CA_GL(glBindFramebuffer(GL_FRAMEBUFFER, sun_opaque_fbo->id()));
    CA_GL(glClearNamedFramebufferfv(sun_opaque_fbo->id(), GL_DEPTH, 0, &far_depth));
    CA_GL(glDepthFunc(GL_LESS));
    CA_GL(glDepthMask(GL_TRUE));
    CA_GL(glProgramUniform1i(sun_depth_program.id(), sun_depth_program.uniform("glazing_pass"), 0));
    sun_depth_program.use();
    CA_GL(glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(3 * patches)));
    // Glazing in front of it: τ multiplied, the nearest depth kept.
    CA_GL(glBindFramebuffer(GL_FRAMEBUFFER, sun_glazing_fbo->id()));
    CA_GL(glClearNamedFramebufferfv(sun_glazing_fbo->id(), GL_COLOR, 0, one));
    CA_GL(glClearNamedFramebufferfv(sun_glazing_fbo->id(), GL_COLOR, 1, one));
    CA_GL(glDepthMask(GL_FALSE));
    CA_GL(glEnable(GL_BLEND));
    CA_GL(glBlendEquationi(0, GL_FUNC_ADD));
    CA_GL(glBlendFunci(0, GL_DST_COLOR, GL_ZERO));
    CA_GL(glBlendEquationi(1, GL_MIN));
    CA_GL(glProgramUniform1i(sun_program.id(), sun_program.uniform("glazing_pass"), 1));
    sun_program.use();
    CA_GL(glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(3 * patches)));
    CA_GL(glDisable(GL_BLEND));
    CA_GL(glDepthMask(GL_TRUE));
    CA_GL(glDisable(GL_DEPTH_TEST));
  }

  // The sky, the sun's disc and the ground where the depth is still clear (kOutsideFragment).
  void draw_outside(const DisplaySun& sun, const glm::dmat4& view_projection, const Vec3& eye,
                    int width, int height) {
    const gl::Program& o = outside_program;
    const glm::mat4 inverse(glm::inverse(view_projection));
    const glm::vec3 e(eye), s(glm::normalize(sun.direction));
    CA_GL(glProgramUniformMatrix4fv(o.id(), o.uniform("pixel_to_world"), 1, GL_FALSE,
                                    &inverse[0][0]));
    CA_GL(glProgramUniform3fv(o.id(), o.uniform("eye"), 1, &e[0]));
    CA_GL(glProgramUniform2f(o.id(), o.uniform("size"), float(width), float(height)));
    CA_GL(glProgramUniform3fv(o.id(), o.uniform("sun_direction"), 1, &s[0]));
    const bool sky_on =
        sun.sky_type >= 1 && sun.sky_type <= 15 && sun.sky_diffuse_horizontal_lx > 0;
    CA_GL(glProgramUniform1i(o.id(), o.uniform("sky_on"), sky_on ? 1 : 0));
    if (sky_on) {
      const CieSky sky(sun.sky_type, sun.direction,
                       SkyScale::diffuse_horizontal_illuminance(sun.sky_diffuse_horizontal_lx));
      const CieSkyType& t = sky.type();
      const double sun_zenith = std::acos(std::clamp(sky.sun_direction().z, -1.0, 1.0));
      const double scale = sky.zenith_luminance() / (t.indicatrix(sun_zenith) * t.gradation(1.0));
      CA_GL(glProgramUniform1f(o.id(), o.uniform("sky_a"), float(t.a)));
      CA_GL(glProgramUniform1f(o.id(), o.uniform("sky_b"), float(t.b)));
      CA_GL(glProgramUniform1f(o.id(), o.uniform("sky_c"), float(t.c)));
      CA_GL(glProgramUniform1f(o.id(), o.uniform("sky_d"), float(t.d)));
      CA_GL(glProgramUniform1f(o.id(), o.uniform("sky_e"), float(t.e)));
      CA_GL(glProgramUniform1f(o.id(), o.uniform("sky_scale"), float(scale)));
      const glm::vec3 tint(sun.sky_tint.r, sun.sky_tint.g, sun.sky_tint.b);
      CA_GL(glProgramUniform3fv(o.id(), o.uniform("sky_tint"), 1, &tint[0]));
    }
    const glm::vec3 ground(sun.ground_radiance.r, sun.ground_radiance.g, sun.ground_radiance.b);
    CA_GL(glProgramUniform3fv(o.id(), o.uniform("ground"), 1, &ground[0]));
    // The disc: E_sun,n / Ω, Ω = 2π (1 − cos r).
    const double disc_radius = 0.5 * kSunDiscDiameterDeg * kDegree;
    const Rgb disc = sun.normal_lx * (1.0 / (2 * kPi * (1 - std::cos(disc_radius))));
    const glm::vec3 l(disc.r, disc.g, disc.b);
    CA_GL(glProgramUniform3fv(o.id(), o.uniform("sun_radiance"), 1, &l[0]));
    CA_GL(glProgramUniform1f(o.id(), o.uniform("sun_chord"), float(2 * std::sin(disc_radius / 2))));
    CA_GL(glProgramUniform1f(o.id(), o.uniform("depth"), 1.0f));
    CA_GL(glEnable(GL_DEPTH_TEST));
    CA_GL(glDepthFunc(GL_LEQUAL));
    CA_GL(glDepthMask(GL_FALSE));
    o.use();
    CA_GL(glBindVertexArray(empty_vao.id()));
    CA_GL(glDrawArrays(GL_TRIANGLES, 0, 3));
    CA_GL(glDepthMask(GL_TRUE));
    CA_GL(glDepthFunc(GL_LESS));
  }

  void smooth_corners() {
    const std::uint32_t n = 3 * patches;
    if (n == 0) return;
    corner_offsets.bind_storage(0);
    corner_patches.bind_storage(1);
    areas.bind_storage(2);
    evaluator.patch_display().bind_storage(3);
    corners.bind_storage(4);
    CA_GL(glProgramUniform1ui(smooth.id(), smooth.uniform("count"), n));
    smooth.use();
    const std::uint32_t groups = (n + kLocal - 1) / kLocal;
    const std::uint32_t x = std::min<std::uint32_t>(groups, 65535);
    CA_GL(glDispatchCompute(x, (groups + x - 1) / x, 1));
    CA_GL(glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT));
  }

  // Luminance (cd/m²) or illuminance (lx) per patch, from the display values.
  std::vector<double> patch_values(bool illuminance) const {
    std::vector<float> d(4 * std::size_t{patches});
    evaluator.patch_display().download(0, d.size() * 4, d.data());
    std::vector<double> v(patches);
    for (std::size_t i = 0; i < patches; ++i)
      v[i] =
          illuminance ? d[4 * i + 3] : Rgb(d[4 * i], d[4 * i + 1], d[4 * i + 2]).luminance() / kPi;
    return v;
  }

  // The drawn pixels of the last pass 1 (every pixel, or a regular subsample of at most
  // kMaxSamples, taken on the GPU by a nearest-pixel blit so that only it is read back):
  // radiance and, with `with_light`, the irradiance of the patch drawn there.
  static constexpr std::size_t kMaxSamples = 16384;
  int sample_width = 0, sample_height = 0;
  std::unique_ptr<gl::Texture2D> sample_hdr, sample_ids;
  std::unique_ptr<gl::Framebuffer> sample_hdr_fbo, sample_ids_fbo;
  std::vector<ViewSample> visible_samples(bool with_light) {
    const std::size_t all = std::size_t(target_width) * target_height;
    const int step = static_cast<int>(std::ceil(std::sqrt(double(all) / double(kMaxSamples))));
    const int w = std::max(1, target_width / step), h = std::max(1, target_height / step);
    if (w != sample_width || h != sample_height || !sample_hdr) {
      sample_hdr = std::make_unique<gl::Texture2D>(GL_RGBA32F, w, h);
      sample_ids = std::make_unique<gl::Texture2D>(GL_R32UI, w, h);
      sample_hdr_fbo = std::make_unique<gl::Framebuffer>();
      sample_hdr_fbo->attach(GL_COLOR_ATTACHMENT0, *sample_hdr);
      sample_hdr_fbo->check_complete();
      sample_ids_fbo = std::make_unique<gl::Framebuffer>();
      sample_ids_fbo->attach(GL_COLOR_ATTACHMENT0, *sample_ids);
      sample_ids_fbo->check_complete();
      sample_width = w;
      sample_height = h;
    }
    CA_GL(glNamedFramebufferReadBuffer(scene_fbo->id(), GL_COLOR_ATTACHMENT0));
    CA_GL(glBlitNamedFramebuffer(scene_fbo->id(), sample_hdr_fbo->id(), 0, 0, target_width,
                                 target_height, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST));
    CA_GL(glNamedFramebufferReadBuffer(scene_fbo->id(), GL_COLOR_ATTACHMENT1));
    CA_GL(glBlitNamedFramebuffer(scene_fbo->id(), sample_ids_fbo->id(), 0, 0, target_width,
                                 target_height, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST));
    CA_GL(glNamedFramebufferReadBuffer(scene_fbo->id(), GL_COLOR_ATTACHMENT0));
    const std::size_t n = std::size_t(w) * h;
    std::vector<float> hdr_pixels(4 * n);
    std::vector<std::uint32_t> id(n);
    CA_GL(glGetTextureImage(sample_hdr->id(), 0, GL_RGBA, GL_FLOAT,
                            static_cast<GLsizei>(hdr_pixels.size() * 4), hdr_pixels.data()));
    CA_GL(glGetTextureImage(sample_ids->id(), 0, GL_RED_INTEGER, GL_UNSIGNED_INT,
                            static_cast<GLsizei>(n * 4), id.data()));
    const std::vector<Rgb> irradiance =
        with_light ? evaluator.patch_irradiance() : std::vector<Rgb>();
    // The luminance of each patch without the direct sun: a pixel far above it is in the sun.
    std::vector<float> d(4 * std::size_t{patches});
    if (patches > 0) evaluator.patch_display().download(0, d.size() * 4, d.data());
    std::vector<ViewSample> out;
    out.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const float* v = &hdr_pixels[4 * i];
      const bool sky = v[3] < kOutsideAlpha + 0.5f;
      if (v[3] < 0 && !sky) continue;
      ViewSample s;
      s.radiance = Rgb(v[0], v[1], v[2]);
      const bool patch = id[i] < patches;
      // Glazing, the outside and sunlit spots do not anchor the display's white; what is seen
      // through a window or is the sky does not adapt the eye (viewer/display_model.h).
      const double ambient =
          patch ? Rgb(d[4 * id[i]], d[4 * id[i] + 1], d[4 * id[i] + 2]).luminance() / kPi : 0.0;
      s.surface = patch && !glazing[id[i]] && !(s.radiance.luminance() > 1.5 * ambient + 1e-3);
      s.outside = sky || (window_drawn && patch && glazing[id[i]]);
      if (patch && id[i] < irradiance.size()) s.light = irradiance[id[i]];
      out.push_back(s);
    }
    return out;
  }

  std::vector<float> read_hdr() const {
    std::vector<float> pixels(4 * std::size_t(target_width) * target_height);
    CA_GL(glGetTextureImage(hdr->id(), 0, GL_RGBA, GL_FLOAT,
                            static_cast<GLsizei>(pixels.size() * 4), pixels.data()));
    return pixels;
  }

  void draw_text(const std::vector<std::pair<glm::vec2, std::string>>& labels, int width,
                 int height) {
    // stb_easy_font: quads of 4 vertices {x, y, z, rgba8}; drawn twice, shadow first.
    std::vector<float> tris;
    for (int pass = 0; pass < 2; ++pass)
      for (const auto& [at, text] : labels) {
        std::vector<char> buffer(text.size() * 270 + 64);
        std::string copy = text;
        unsigned char colour[4] = {255, 255, 255, 255};
        const float scale = 2;
        const int quads = stb_easy_font_print(0, 0, copy.data(), colour, buffer.data(),
                                              static_cast<int>(buffer.size()));
        const float* q = reinterpret_cast<const float*>(buffer.data());
        const float shade = pass == 0 ? 0.0f : 1.0f;
        const float shift = pass == 0 ? 1.5f : 0.0f;
        for (int i = 0; i < quads; ++i) {
          const int order[6] = {0, 1, 2, 0, 2, 3};
          for (int k : order) {
            const float* v = q + 4 * (4 * i + k);
            tris.insert(tris.end(), {at.x + scale * v[0] + shift, at.y + scale * v[1] + shift,
                                     shade, shade, shade, 1});
          }
        }
      }
    if (tris.empty()) return;
    gl::Buffer vertices(tris.size() * 4, tris.data());
    CA_GL(glVertexArrayVertexBuffer(text_vao.id(), 0, vertices.id(), 0, 6 * sizeof(float)));
    CA_GL(glEnableVertexArrayAttrib(text_vao.id(), 0));
    CA_GL(glEnableVertexArrayAttrib(text_vao.id(), 1));
    CA_GL(glVertexArrayAttribFormat(text_vao.id(), 0, 2, GL_FLOAT, GL_FALSE, 0));
    CA_GL(glVertexArrayAttribFormat(text_vao.id(), 1, 4, GL_FLOAT, GL_FALSE, 2 * sizeof(float)));
    CA_GL(glVertexArrayAttribBinding(text_vao.id(), 0, 0));
    CA_GL(glVertexArrayAttribBinding(text_vao.id(), 1, 0));
    text_program.use();
    CA_GL(glProgramUniform2f(text_program.id(), text_program.uniform("size"), float(width),
                             float(height)));
    CA_GL(glBindVertexArray(text_vao.id()));
    CA_GL(glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(tris.size() / 6)));
  }
};

Renderer::Renderer(const Model& tables, const DisplaySource& evaluator)
    : impl_(std::make_unique<Impl>(tables, evaluator)) {}

Renderer::~Renderer() = default;

void Renderer::set_grid_overlay(const GridOverlay* overlay) { impl_->grid_overlay = overlay; }

void Renderer::set_layout(const std::vector<std::array<Vec3, 3>>* corners) {
  Impl& m = *impl_;
  m.use_layout = corners != nullptr;
  if (!corners) return;
  CA_CHECK_EQ(corners->size(), m.patches);
  std::vector<float> pos;
  pos.reserve(9 * corners->size());
  for (const auto& tri : *corners)
    for (const Vec3& v : tri)
      for (int k = 0; k < 3; ++k) pos.push_back(static_cast<float>(v[k] - m.origin[k]));
  m.layout_positions =
      gl::Buffer(std::max<std::size_t>(16, pos.size() * 4), pos.empty() ? nullptr : pos.data());
}

Image Renderer::render(const Camera& camera, int width, int height, const RenderSettings& settings,
                       RenderInfo* info) {
  RenderInfo local;
  draw(camera, width, height, settings, info ? info : &local);
  if (info) info->patch_ids = read_patch_ids();
  return read_image();
}

void Renderer::draw(const Camera& camera_in, int width, int height, const RenderSettings& settings,
                    RenderInfo* info) {
  Impl& m = *impl_;
  if (width < 16 || height < 16 || width > 16384 || height > 16384)
    throw InputError("--size: " + std::to_string(width) + "x" + std::to_string(height) +
                     " is outside 16x16 .. 16384x16384");
  Camera camera = camera_in;
  camera.origin = m.origin;
  const bool smooth = settings.shading == Shading::Smooth;
  if (smooth) m.smooth_corners();

  // The false-colour scale, from the patches.
  RenderInfo local;
  RenderInfo& out = info ? *info : local;
  const bool false_colour = settings.quantity != DisplayQuantity::Colour;
  if (false_colour) {
    const std::vector<double> values =
        m.patch_values(settings.quantity == DisplayQuantity::FalseIlluminance);
    false_colour_range(values, m.tables.patch_area, &out.false_lo, &out.false_hi);
    if (settings.false_lo) out.false_lo = *settings.false_lo;
    if (settings.false_hi) out.false_hi = *settings.false_hi;
    if (!(out.false_lo > 0 && out.false_hi > out.false_lo))
      throw InputError("--false-range: needs 0 < LO < HI");
  }

  // The sun's maps, then pass 1: radiance (display values plus the sun per pixel) and ids.
  const DisplaySun sun = m.evaluator.display_sun();
  const bool sun_on = sun.normal_lx.max_component() > 0 && m.patches > 0;
  const glm::mat4 sun_vp(m.sun_view_projection(glm::normalize(sun.direction)));
  if (sun_on) m.update_sun_maps(sun.direction, sun_vp);
  // The back of an opaque patch is not drawn (culled), so the plan looks through the ceiling
  // and an elevation through nothing that faces away. Glazing is seen from both sides: a window
  // can be picked and judged from inside.
  m.begin_scene_pass(width, height);
  m.positions.bind_storage(0);
  m.triangles.bind_storage(1);
  (smooth ? m.corners : m.evaluator.patch_display()).bind_storage(2);
  m.layout_positions.bind_storage(3);
  m.two_sided.bind_storage(4);
  m.evaluator.patch_surface().bind_storage(5);
  m.normals.bind_storage(6);
  const gl::Program& pp = m.patch_program;
  CA_GL(glProgramUniform1i(pp.id(), pp.uniform("sun_on"), sun_on ? 1 : 0));
  if (sun_on) {
    const glm::vec3 dir(glm::normalize(sun.direction)),
        lx(sun.normal_lx.r, sun.normal_lx.g, sun.normal_lx.b);
    CA_GL(glProgramUniform3fv(pp.id(), pp.uniform("sun_direction"), 1, &dir[0]));
    CA_GL(glProgramUniform3fv(pp.id(), pp.uniform("sun_lx"), 1, &lx[0]));
    CA_GL(glProgramUniformMatrix4fv(pp.id(), pp.uniform("sun_vp"), 1, GL_FALSE, &sun_vp[0][0]));
    CA_GL(glProgramUniform1f(pp.id(), pp.uniform("sun_texel"),
                             static_cast<float>(2 * m.radius / Impl::kSunMapSize)));
    CA_GL(glProgramUniform1f(pp.id(), pp.uniform("sun_depth_per_metre"),
                             static_cast<float>(1.0 / (3 * m.radius))));
    CA_GL(glBindTextureUnit(1, m.sun_depth->id()));
    CA_GL(glBindTextureUnit(2, m.sun_tau->id()));
    CA_GL(glBindTextureUnit(3, m.sun_pane->id()));
    CA_GL(glProgramUniform1i(pp.id(), pp.uniform("sun_depth"), 1));
    CA_GL(glProgramUniform1i(pp.id(), pp.uniform("sun_tau"), 2));
    CA_GL(glProgramUniform1i(pp.id(), pp.uniform("sun_pane"), 3));
  }
  CA_GL(glProgramUniform1i(m.patch_program.id(), m.patch_program.uniform("use_layout"),
                           m.use_layout ? 1 : 0));
  const glm::mat4 vp(camera.view_projection(double(width) / height));
  CA_GL(glProgramUniformMatrix4fv(m.patch_program.id(), m.patch_program.uniform("view_projection"),
                                  1, GL_FALSE, &vp[0][0]));
  CA_GL(glProgramUniform1i(m.patch_program.id(), m.patch_program.uniform("per_corner"),
                           smooth ? 1 : 0));
  // A perspective view of the model's own geometry looks through its windows: the opaque
  // patches, then the outside where nothing was drawn, then the glazing multiplies what lies
  // behind it by its transmittance (docs/viewer.md "Through the window"). Elsewhere the
  // glazing shows the daylight it lets through as a surface.
  m.window_drawn = !camera.orthographic && !camera.projection && !m.use_layout;
  CA_GL(glProgramUniform1i(pp.id(), pp.uniform("window"), m.window_drawn ? 1 : 0));
  CA_GL(glProgramUniform1i(pp.id(), pp.uniform("kinds"), 1));
  pp.use();
  CA_GL(glBindVertexArray(m.empty_vao.id()));
  CA_GL(glEnable(GL_CULL_FACE));
  CA_GL(glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(3 * m.patches)));
  CA_GL(glDisable(GL_CULL_FACE));
  if (m.window_drawn) {
    m.draw_outside(sun, camera.view_projection(double(width) / height), camera.eye - m.origin,
                   width, height);
    CA_GL(glDepthMask(GL_FALSE));
    CA_GL(glEnablei(GL_BLEND, 0));
    CA_GL(glBlendEquationi(0, GL_FUNC_ADD));
    CA_GL(glBlendFuncSeparatei(0, GL_DST_COLOR, GL_ZERO, GL_ONE, GL_ZERO));  // rgb·τ, alpha: lx
  }
  CA_GL(glProgramUniform1i(pp.id(), pp.uniform("kinds"), 2));
  pp.use();
  CA_GL(glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(3 * m.patches)));
  CA_GL(glDisablei(GL_BLEND, 0));
  CA_GL(glDepthMask(GL_TRUE));
  CA_GL(glDisable(GL_DEPTH_TEST));

  // The display model, from the pixels in view.
  if (!false_colour)
    out.display =
        choose_display_mapping(settings.display, settings.exposure,
                               m.visible_samples(settings.display == DisplayMode::Perceived));
  out.ev = out.display.ev;

  // Pass 2: display values (and the legend bar), then the legend's labels.
  CA_GL(glBindFramebuffer(GL_FRAMEBUFFER, m.display_fbo->id()));
  const gl::Program& d = m.display_program;
  CA_GL(glBindTextureUnit(0, m.hdr->id()));
  CA_GL(glProgramUniform1i(d.id(), d.uniform("hdr"), 0));
  CA_GL(glProgramUniform1f(d.id(), d.uniform("depth"), 0.0f));
  CA_GL(glProgramUniform1i(d.id(), d.uniform("quantity"), static_cast<int>(settings.quantity)));
  CA_GL(
      glProgramUniform1f(d.id(), d.uniform("k"), static_cast<float>(exposure_scale_of_ev(out.ev))));
  CA_GL(glProgramUniform1i(d.id(), d.uniform("perceived"),
                           out.display.mode == DisplayMode::Perceived ? 1 : 0));
  const glm::mat3 adaptation(out.display.adaptation);
  CA_GL(glProgramUniformMatrix3fv(d.id(), d.uniform("adaptation"), 1, GL_FALSE, &adaptation[0][0]));
  std::array<float, DisplayMapping::kCurvePoints> curve;
  std::copy(out.display.curve.begin(), out.display.curve.end(), curve.begin());
  CA_GL(
      glProgramUniform1fv(d.id(), d.uniform("curve"), DisplayMapping::kCurvePoints, curve.data()));
  CA_GL(glProgramUniform1f(d.id(), d.uniform("log_lo"), static_cast<float>(out.display.log_lo)));
  CA_GL(glProgramUniform1f(d.id(), d.uniform("log_hi"), static_cast<float>(out.display.log_hi)));
  CA_GL(glProgramUniform1f(d.id(), d.uniform("lo"), static_cast<float>(out.false_lo)));
  CA_GL(glProgramUniform1f(d.id(), d.uniform("hi"), static_cast<float>(out.false_hi)));
  // The grid planes' scale: the view's in false colour of illuminance, else their own.
  const GridOverlay* grids = m.grid_overlay;
  if (grids) {
    const bool same = settings.quantity == DisplayQuantity::FalseIlluminance;
    out.grid_lo = same ? out.false_lo : grids->lo;
    out.grid_hi = same ? out.false_hi : grids->hi;
  }
  const bool grid_legend = grids && settings.legend && !false_colour;
  const bool legend = (false_colour && settings.legend) || grid_legend;
  const double legend_lo = grid_legend ? out.grid_lo : out.false_lo;
  const double legend_hi = grid_legend ? out.grid_hi : out.false_hi;
  const float bar_w = std::max(12.0f, 0.03f * float(width)), margin = 0.05f * float(height);
  const float x0 = float(width) - bar_w - 130, y0 = margin, y1 = float(height) - margin;
  const float rect[4] = {x0, y0, legend ? x0 + bar_w : x0 - 1, y1};
  CA_GL(glProgramUniform4fv(d.id(), d.uniform("legend"), 1, rect));
  d.use();
  CA_GL(glBindVertexArray(m.empty_vao.id()));
  CA_GL(glDrawArrays(GL_TRIANGLES, 0, 3));
  if (grids) {
    if (!m.grid_pass) m.grid_pass = std::make_unique<GridOverlayPass>();
    m.grid_pass->draw(*grids, vp, m.origin, out.grid_lo, out.grid_hi);
    if (legend) {  // the legend bar again, over any plane
      d.use();
      CA_GL(glBindVertexArray(m.empty_vao.id()));
      CA_GL(glEnable(GL_SCISSOR_TEST));
      CA_GL(glScissor(static_cast<GLint>(x0), static_cast<GLint>(y0),
                      static_cast<GLsizei>(std::ceil(bar_w)),
                      static_cast<GLsizei>(std::ceil(y1 - y0))));
      CA_GL(glDrawArrays(GL_TRIANGLES, 0, 3));
      CA_GL(glDisable(GL_SCISSOR_TEST));
    }
  }
  if (legend) {
    const char* unit =
        grid_legend || settings.quantity == DisplayQuantity::FalseIlluminance ? "lx" : "cd/m2";
    std::vector<std::pair<glm::vec2, std::string>> labels;
    const double decades = std::log10(legend_hi / legend_lo);
    const int steps = std::max(1, static_cast<int>(std::round(decades)));
    for (int s = 0; s <= steps; ++s) {
      const double t = double(s) / steps;
      const double v = legend_lo * std::pow(legend_hi / legend_lo, t);
      const float y_up = y0 + float(t) * (y1 - y0);
      labels.push_back({{x0 + bar_w + 6, float(height) - y_up - 7}, label(v, unit)});
    }
    if (grids && settings.quantity == DisplayQuantity::FalseLuminance)
      labels.push_back({{8, 8},
                        "grid planes: " + label(out.grid_lo, "lx") + " (blue) .. " +
                            label(out.grid_hi, "lx") + " (red)"});
    m.draw_text(labels, width, height);
  }

  CA_GL(glBindFramebuffer(GL_FRAMEBUFFER, 0));
}

std::vector<float> Renderer::sun_factors(const Camera& camera_in, int width, int height) {
  Impl& m = *impl_;
  if (width < 16 || height < 16 || width > 16384 || height > 16384)
    throw InputError("--size: " + std::to_string(width) + "x" + std::to_string(height) +
                     " is outside 16x16 .. 16384x16384");
  std::vector<float> out(std::size_t(width) * height, 0.0f);
  const DisplaySun sun = m.evaluator.display_sun();
  if (!(sun.normal_lx.max_component() > 0) || m.patches == 0) return out;
  Camera camera = camera_in;
  camera.origin = m.origin;
  const glm::mat4 sun_vp(m.sun_view_projection(glm::normalize(sun.direction)));
  m.update_sun_maps(sun.direction, sun_vp);
  m.begin_scene_pass(width, height);
  m.positions.bind_storage(0);
  m.triangles.bind_storage(1);
  m.evaluator.patch_display().bind_storage(2);
  m.layout_positions.bind_storage(3);
  m.two_sided.bind_storage(4);
  m.evaluator.patch_surface().bind_storage(5);
  m.normals.bind_storage(6);
  const gl::Program& p = m.sun_factor_program;
  const glm::vec3 dir(glm::normalize(sun.direction));
  const glm::mat4 vp(camera.view_projection(double(width) / height));
  CA_GL(glProgramUniform1i(p.id(), p.uniform("sun_on"), 1));
  CA_GL(glProgramUniform3fv(p.id(), p.uniform("sun_direction"), 1, &dir[0]));
  CA_GL(glProgramUniformMatrix4fv(p.id(), p.uniform("sun_vp"), 1, GL_FALSE, &sun_vp[0][0]));
  CA_GL(glProgramUniform1f(p.id(), p.uniform("sun_texel"),
                           static_cast<float>(2 * m.radius / Impl::kSunMapSize)));
  CA_GL(glProgramUniform1f(p.id(), p.uniform("sun_depth_per_metre"),
                           static_cast<float>(1.0 / (3 * m.radius))));
  CA_GL(glProgramUniformMatrix4fv(p.id(), p.uniform("view_projection"), 1, GL_FALSE, &vp[0][0]));
  CA_GL(glProgramUniform1i(p.id(), p.uniform("per_corner"), 0));
  CA_GL(glProgramUniform1i(p.id(), p.uniform("use_layout"), 0));
  CA_GL(glProgramUniform1i(p.id(), p.uniform("kinds"), 1));
  CA_GL(glBindTextureUnit(1, m.sun_depth->id()));
  CA_GL(glBindTextureUnit(2, m.sun_tau->id()));
  CA_GL(glBindTextureUnit(3, m.sun_pane->id()));
  CA_GL(glProgramUniform1i(p.id(), p.uniform("sun_depth"), 1));
  CA_GL(glProgramUniform1i(p.id(), p.uniform("sun_tau"), 2));
  CA_GL(glProgramUniform1i(p.id(), p.uniform("sun_pane"), 3));
  p.use();
  CA_GL(glBindVertexArray(m.empty_vao.id()));
  CA_GL(glEnable(GL_CULL_FACE));
  CA_GL(glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(3 * m.patches)));
  CA_GL(glDisable(GL_CULL_FACE));
  CA_GL(glDisable(GL_DEPTH_TEST));
  CA_GL(glBindFramebuffer(GL_FRAMEBUFFER, 0));
  m.window_drawn = false;
  const std::vector<float> rgba = m.read_hdr();
  for (int y = 0; y < height; ++y)  // GL's first row is the bottom one
    for (int x = 0; x < width; ++x)
      out[std::size_t(y) * width + x] =
          std::max(0.0f, rgba[4 * (std::size_t(height - 1 - y) * width + x)]);
  return out;
}

Image Renderer::read_image() const {
  const Impl& m = *impl_;
  CA_CHECK(m.ldr != nullptr);
  Image image;
  image.width = m.target_width;
  image.height = m.target_height;
  image.rgba.resize(4 * std::size_t(m.target_width) * m.target_height);
  std::vector<std::uint8_t> rows(image.rgba.size());
  CA_GL(glPixelStorei(GL_PACK_ALIGNMENT, 1));
  CA_GL(glGetTextureImage(m.ldr->id(), 0, GL_RGBA, GL_UNSIGNED_BYTE,
                          static_cast<GLsizei>(rows.size()), rows.data()));
  const std::size_t stride = 4 * std::size_t(m.target_width);
  for (int y = 0; y < m.target_height; ++y)  // GL's first row is the bottom one
    std::copy_n(rows.data() + (m.target_height - 1 - y) * stride, stride,
                image.rgba.data() + y * stride);
  return image;
}

std::vector<float> Renderer::read_radiance() const {
  const Impl& m = *impl_;
  CA_CHECK(m.hdr != nullptr);
  const std::vector<float> rgba = m.read_hdr();
  const std::size_t w = std::size_t(m.target_width);
  std::vector<float> out(3 * w * m.target_height);
  for (int y = 0; y < m.target_height; ++y)  // GL's first row is the bottom one
    for (std::size_t x = 0; x < w; ++x) {
      const float* v = &rgba[4 * ((m.target_height - 1 - y) * w + x)];
      const bool drawn = v[3] >= 0 || v[3] < kOutsideAlpha + 0.5f;
      for (int c = 0; c < 3; ++c) out[3 * (y * w + x) + c] = drawn ? v[c] : 0.0f;
    }
  return out;
}

std::vector<std::uint32_t> Renderer::read_patch_ids() const {
  const Impl& m = *impl_;
  CA_CHECK(m.ids != nullptr);
  std::vector<std::uint32_t> flipped(std::size_t(m.target_width) * m.target_height),
      out(flipped.size());
  CA_GL(glGetTextureImage(m.ids->id(), 0, GL_RED_INTEGER, GL_UNSIGNED_INT,
                          static_cast<GLsizei>(flipped.size() * 4), flipped.data()));
  for (int y = 0; y < m.target_height; ++y)
    std::copy_n(flipped.data() + std::size_t(m.target_height - 1 - y) * m.target_width,
                m.target_width, out.data() + std::size_t(y) * m.target_width);
  return out;
}

std::uint32_t Renderer::patch_at(int x, int y) const {
  const Impl& m = *impl_;
  if (!m.ids || x < 0 || y < 0 || x >= m.target_width || y >= m.target_height)
    return RenderInfo::kNoPatch;
  std::uint32_t id = RenderInfo::kNoPatch;
  CA_GL(glGetTextureSubImage(m.ids->id(), 0, x, m.target_height - 1 - y, 0, 1, 1, 1, GL_RED_INTEGER,
                             GL_UNSIGNED_INT, 4, &id));
  return id;
}

void Renderer::blit(int x, int y, int width, int height) const {
  const Impl& m = *impl_;
  CA_CHECK(m.display_fbo != nullptr);
  CA_GL(glBlitNamedFramebuffer(m.display_fbo->id(), 0, 0, 0, m.target_width, m.target_height, x, y,
                               x + width, y + height, GL_COLOR_BUFFER_BIT, GL_NEAREST));
}

void write_png(const Image& image, const std::string& path) {
  if (stbi_write_png(path.c_str(), image.width, image.height, 4, image.rgba.data(),
                     4 * image.width) == 0)
    throw InputError("--screenshot: cannot write PNG \"" + path + "\"");
}

}  // namespace ca
