// Openings of the envelope and the culling of dome nodes no opening is seen in
// (precompute/openings.h, precompute/portal_culling.h, docs/method.md "Direct light").
#include "precompute/portal_culling.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "common/light/sky_dome.h"
#include "common/scene/patches.h"
#include "common/scene/scene.h"
#include "precompute/direct_light.h"
#include "precompute/openings.h"
#include "precompute/ray_scene.h"
#include "tests/precompute/code_scene.h"

namespace ca {
namespace {

using test::SceneBuilder;
using test::Window;

// A scene's patches, its rays and its culling.
struct Built {
  PatchMesh mesh;
  RayDevice device;
  std::unique_ptr<RayScene> rays;
  std::unique_ptr<PortalCulling> culling;
};

std::unique_ptr<Built> build(const Scene& scene) {
  auto b = std::make_unique<Built>();
  b->mesh = make_patches(scene);
  b->rays = std::make_unique<RayScene>(b->device, b->mesh, [&](MaterialId m) {
    return scene.materials[m.value].kind == MaterialKind::Glazing;
  });
  b->culling = std::make_unique<PortalCulling>(*b->rays, b->mesh);
  return b;
}

Scene window_room_example() {
  return load_scene(std::string(CA_SOURCE_DIR) + "/examples/window-room/scene.json");
}

// A 2 × 3 × 2.5 m room (inward faces) without its face `missing` (0..5: −x, +x, −y, +y, −z, +z).
Scene box_without_face(int missing, double patch_size) {
  SceneBuilder b(patch_size);
  const MaterialId wall = b.diffuse("wall", 0.5);
  b.box({0, 1, 2}, {0, 1.5, 3}, {0, 1.25, 2.5}, true, [&](const Vec3& n, const Vec3&) {
    const int face = n.x != 0   ? (n.x > 0 ? 0 : 1)
                     : n.y != 0 ? (n.y > 0 ? 2 : 3)
                                : (n.z > 0 ? 4 : 5);
    return face == missing ? MaterialId::invalid() : wall;
  });
  return b.scene();
}

// A closed box seen from outside (outward faces): every patch is exterior.
Scene building_from_outside() {
  SceneBuilder b(0.5);
  const MaterialId wall = b.diffuse("wall", 0.5);
  b.box({0, 1, 2}, {0, 1, 2}, {0, 1.5, 3}, false, [&](const Vec3&, const Vec3&) { return wall; });
  return b.scene();
}

std::size_t patches_inside(const Built& b) {
  std::size_t n = 0;
  for (const Patch& p : b.mesh.patches)
    n += b.culling->inside(b.rays->spawn_ray(p.centroid, p.normal, p.normal).origin) ? 1 : 0;
  return n;
}

TEST(Openings, WindowRoomExampleHasOnePaneAndNoHole) {
  const Scene scene = window_room_example();
  const auto b = build(scene);
  const Openings& o = b->culling->openings();
  EXPECT_EQ(o.panes, 1u);
  EXPECT_EQ(o.holes, 0u);
  EXPECT_GT(o.openings.size(), 1u);  // the pane in several spheres
  // The facade (outside) is not in the envelope; the room, the reveals and the glass are.
  for (std::uint32_t i = 0; i < b->mesh.size(); ++i) {
    const std::string& m = scene.materials[b->mesh.patches[i].material.value].name;
    EXPECT_EQ(b->culling->in_envelope(PatchId(i)), m != "facade") << m;
  }
  // Every sphere is on the pane (its plane y = -4.3 of the world frame).
  for (const Opening& op : o.openings) {
    EXPECT_TRUE(op.glazing);
    EXPECT_NEAR(op.centre.y, -4.3, op.radius);
  }
}

TEST(Openings, CodeWindowRoomOpenHasOneHoleGlazedOnePane) {
  for (const double tau : {0.5, 0.8}) {
    const auto open = build(test::window_room(Window::Open, tau));
    EXPECT_GE(open->culling->openings().holes, 1u);
    EXPECT_EQ(open->culling->openings().panes, 0u);
    EXPECT_GT(open->culling->openings().boundary_edges, 3u);
    for (const Opening& op : open->culling->openings().openings) {
      EXPECT_FALSE(op.glazing);
      EXPECT_NEAR(op.centre.y, 0, 1e-9);  // the south wall's window
      EXPECT_GT(op.centre.x, 1 - op.radius);
      EXPECT_LT(op.centre.x, 2 + op.radius);
    }
    const auto glazed = build(test::window_room(Window::Glazed, tau));
    EXPECT_EQ(glazed->culling->openings().holes, 0u);
    EXPECT_EQ(glazed->culling->openings().panes, 1u);
    EXPECT_EQ(glazed->culling->openings().boundary_edges, 0u);
    // Every room patch is inside the envelope; the pane is in it (its front sees the sky).
    EXPECT_EQ(patches_inside(*open), open->mesh.size());
    for (std::uint32_t i = 0; i < glazed->mesh.size(); ++i)
      EXPECT_TRUE(glazed->culling->in_envelope(PatchId(i)));
  }
}

TEST(Openings, MissingFaceIsOneBigHole) {
  for (int face = 0; face < 6; ++face) {
    const auto b = build(box_without_face(face, face % 2 ? 0.4 : 0.7));
    EXPECT_GE(b->culling->openings().holes, 1u) << face;
    EXPECT_EQ(b->culling->openings().panes, 0u) << face;
  }
}

TEST(Openings, OutsideOfABuildingIsNeverCulled) {
  const auto b = build(building_from_outside());
  EXPECT_EQ(patches_inside(*b), 0u);
  for (std::uint32_t i = 0; i < b->mesh.size(); ++i) {
    EXPECT_FALSE(b->culling->in_envelope(PatchId(i)));
    const Receiver r = patch_receiver(b->mesh, PatchId(i), 4);
    EXPECT_FALSE(b->culling->for_receiver(r).active());
  }
}

// Rays into a node from every point of the receiver, at its corners, centre and random points.
bool any_ray_escapes(const RayScene& rays, const Receiver& r, const std::array<Vec3, 3>& c,
                     std::uint64_t key) {
  std::vector<Vec3> directions{c[0], c[1], c[2], glm::normalize(c[0] + c[1] + c[2])};
  std::uint64_t h = key * 0x9e3779b97f4a7c15ull + 1;
  for (int k = 0; k < 12; ++k) {
    h ^= h << 13;
    h ^= h >> 7;
    h ^= h << 17;
    double u = static_cast<double>(h >> 40) / 16777216.0;
    double v = static_cast<double>(h & 0xffffff) / 16777216.0;
    if (u + v > 1) u = 1 - u, v = 1 - v;
    directions.push_back(glm::normalize(c[0] * (1 - u - v) + c[1] * u + c[2] * v));
  }
  for (const Vec3& p : r.points)
    for (const Vec3& d : directions) {
      if (glm::dot(d, r.normal) <= 1e-9) continue;
      if (rays.trace_through_glazing(rays.spawn_ray(p, r.normal, d)).hit.escaped()) return true;
    }
  return false;
}

// Every culled node, of the sky and of the ground, traced anyway: blocked.
void expect_culled_nodes_blocked(const Scene& scene, int points, int stride,
                                 std::size_t* culled_out = nullptr) {
  const auto b = build(scene);
  const SkyDome dome(4);
  const std::vector<double> half = node_half_angles(dome);
  std::size_t culled = 0, receivers = 0;
  for (std::uint32_t i = 0; i < b->mesh.size(); i += stride) {
    if (b->rays->is_glazing(PatchId(i))) continue;
    const Receiver r = patch_receiver(b->mesh, PatchId(i), points);
    const ReceiverCulling cull = b->culling->for_receiver(r);
    receivers += cull.active() ? 1 : 0;
    for (std::uint32_t n = 0; n < dome.size(); ++n) {
      const SkyNode& node = dome.node(SkyNodeId(n));
      for (const bool ground : {false, true}) {
        std::array<Vec3, 3> c = node.corners;
        Vec3 centre = node.centre;
        if (ground) {
          for (Vec3& v : c) v.z = -v.z;
          centre.z = -centre.z;
        }
        if (!cull.culled(centre, half[n])) continue;
        ++culled;
        EXPECT_FALSE(any_ray_escapes(*b->rays, r, c, n * 2 + ground))
            << "patch " << i << " node " << n << (ground ? " (ground)" : " (sky)");
      }
    }
  }
  EXPECT_GT(receivers, 0u);
  EXPECT_GT(culled, 0u);
  if (culled_out) *culled_out = culled;
}

TEST(PortalCulling, CulledNodesAreBlockedInTheCodeWindowRooms) {
  expect_culled_nodes_blocked(test::window_room(Window::Open), 4, 7);
  expect_culled_nodes_blocked(test::window_room(Window::Glazed, 0.6), 1, 5);
}

TEST(PortalCulling, CulledNodesAreBlockedWithAMissingFace) {
  for (int face : {1, 3, 5}) expect_culled_nodes_blocked(box_without_face(face, 0.5), 4, 3);
}

TEST(PortalCulling, CulledNodesAreBlockedInTheWindowRoomExample) {
  expect_culled_nodes_blocked(window_room_example(), 4, 41);
}

// Single rays (ReceiverCulling::misses against every opening): a ray that misses every opening
// sphere is blocked; some rays of each scene are skipped that way, and some escape.
void expect_missing_rays_blocked(const Scene& scene, int points, int stride) {
  const auto b = build(scene);
  std::size_t skipped = 0, escaped = 0;
  std::uint64_t h = 88172645463325252ull;
  auto next = [&h] {
    h ^= h << 13;
    h ^= h >> 7;
    h ^= h << 17;
    return static_cast<double>(h >> 11) / 9007199254740992.0;
  };
  for (std::uint32_t i = 0; i < b->mesh.size(); i += stride) {
    if (b->rays->is_glazing(PatchId(i))) continue;
    const Receiver r = patch_receiver(b->mesh, PatchId(i), points);
    const ReceiverCulling cull = b->culling->for_receiver(r);
    if (!cull.active()) continue;
    std::vector<std::uint32_t> all(cull.cones());
    for (std::uint32_t k = 0; k < all.size(); ++k) all[k] = k;
    for (const Vec3& p : r.points)
      for (int k = 0; k < 64; ++k) {
        // Uniform on the hemisphere in front.
        const double z = next(), phi = 2 * kPi * next(), s = std::sqrt(1 - z * z);
        Vec3 d(s * std::cos(phi), s * std::sin(phi), z);
        if (glm::dot(d, r.normal) < 0) d = -d;
        if (glm::dot(d, r.normal) <= 1e-9) continue;
        const Ray ray = b->rays->spawn_ray(p, r.normal, d);
        const bool out = b->rays->trace_through_glazing(ray).hit.escaped();
        escaped += out ? 1 : 0;
        if (!cull.misses(ray.origin, d, all)) continue;
        ++skipped;
        EXPECT_FALSE(out) << "patch " << i << " direction " << d.x << " " << d.y << " " << d.z;
      }
  }
  EXPECT_GT(skipped, 0u);
  EXPECT_GT(escaped, 0u);
}

TEST(PortalCulling, RaysThatMissEveryOpeningAreBlocked) {
  expect_missing_rays_blocked(test::window_room(Window::Open), 4, 5);
  expect_missing_rays_blocked(test::window_room(Window::Glazed, 0.6), 1, 3);
  expect_missing_rays_blocked(box_without_face(3, 0.5), 4, 3);
  expect_missing_rays_blocked(window_room_example(), 4, 37);
}

// With and without culling: the same entries and terms to the bit, and the rays not cast are
// exactly those counted as culled.
// `unoccluded` receives the rays saved on receivers with nothing in front of them.
void expect_same_direct_light(const Scene& scene, int sky_level, int points, int stride,
                              std::uint64_t* unoccluded) {
  const auto b = build(scene);
  const SkyDome dome(sky_level);
  auto no_emitter = [](PatchId) { return MaterialId::invalid(); };
  DirectLightSettings on, off;
  off.cull_openings = false;
  const DirectLight culled(*b->rays, b->mesh, dome, {}, no_emitter, on);
  const DirectLight traced(*b->rays, b->mesh, dome, {}, no_emitter, off);
  std::uint64_t saved = 0;
  for (std::uint32_t i = 0; i < b->mesh.size(); i += stride) {
    const Receiver r = patch_receiver(b->mesh, PatchId(i), points);
    const ReceiverDirectLight a = culled.compute(r, i), t = traced.compute(r, i);
    ASSERT_EQ(a.sky.size(), t.sky.size()) << i;
    for (std::size_t k = 0; k < a.sky.size(); ++k) {
      EXPECT_EQ(a.sky[k].node, t.sky[k].node);
      EXPECT_EQ(a.sky[k].glazing, t.sky[k].glazing);
      EXPECT_EQ(a.sky[k].fraction, t.sky[k].fraction);
    }
    ASSERT_EQ(a.terms.size(), t.terms.size()) << i;
    for (std::size_t k = 0; k < a.terms.size(); ++k)
      EXPECT_EQ(a.terms[k].coefficient, t.terms[k].coefficient);
    EXPECT_EQ(t.rays_culled, 0u);
    EXPECT_EQ(t.rays_unoccluded, 0u);
    EXPECT_EQ(a.rays + a.rays_culled + a.rays_unoccluded, t.rays) << i;
    saved += a.rays_culled;
    *unoccluded += a.rays_unoccluded;
  }
  // A sensor in the middle of the room, several rays per leaf.
  Receiver sensor{{Vec3(1.5, 1.5, 0.8)}, glm::normalize(Vec3(0.1, -0.3, 1)), 3};
  const ReceiverDirectLight a = culled.compute(sensor, 1ull << 40),
                            t = traced.compute(sensor, 1ull << 40);
  EXPECT_EQ(a.sky.size(), t.sky.size());
  EXPECT_EQ(a.rays + a.rays_culled + a.rays_unoccluded, t.rays);
  EXPECT_GT(saved + *unoccluded, 0u);
}

TEST(PortalCulling, SameDirectLightWithAndWithoutCulling) {
  std::uint64_t unoccluded = 0;
  expect_same_direct_light(test::window_room(Window::Open), 5, 4, 3, &unoccluded);
  expect_same_direct_light(test::window_room(Window::Glazed, 0.7), 4, 16, 5, &unoccluded);
  expect_same_direct_light(box_without_face(2, 0.45), 4, 1, 2, &unoccluded);
}

// A building seen from outside with a canopy over one facade and a chimney on the roof: most
// of its outside has nothing in front of it (visible with no ray), the walls under the canopy
// and the roof around the chimney do, and both kinds come out as when every ray is traced.
Scene building_with_canopy_and_chimney() {
  SceneBuilder b(0.5);
  const MaterialId wall = b.diffuse("wall", 0.5);
  auto all = [&](const Vec3&, const Vec3&) { return wall; };
  b.box({0, 2, 4}, {0, 1.5, 3}, {0, 1.5, 3}, false, all);
  b.box({1, 3}, {-1.2, 0}, {2.0, 2.1}, false, all);   // canopy over the y = 0 facade
  b.box({2.8, 3.4}, {2, 2.6}, {3, 4.2}, false, all);  // chimney on the roof
  return b.scene();
}

TEST(PortalCulling, ReceiversWithNothingInFrontNeedNoRayAndGiveTheSameLight) {
  std::uint64_t unoccluded = 0;
  expect_same_direct_light(building_from_outside(), 4, 4, 1, &unoccluded);
  EXPECT_GT(unoccluded, 0u);
  unoccluded = 0;
  expect_same_direct_light(building_with_canopy_and_chimney(), 4, 4, 1, &unoccluded);
  EXPECT_GT(unoccluded, 0u);
}

TEST(PortalCulling, SameFileWithAndWithoutCullingAndTheReportCountsSavedRays) {
  Scene scene = test::window_room(Window::Glazed, 0.75);
  scene.sensors.push_back({"desk", Vec3(1.5, 1.5, 0.85), Vec3(0, 0, 1)});
  scene.sensors.push_back({"wall", Vec3(0.01, 1.2, 1.2), Vec3(1, 0, 0)});
  PrecomputeSettings s = test::quick_settings();
  const PrecomputeResult on = run_precompute(scene, s, nullptr);
  s.cull_openings = false;
  const PrecomputeResult off = run_precompute(scene, s, nullptr);
  const auto& ron = on.report["rays"];
  const auto& roff = off.report["rays"];
  EXPECT_GT(ron["direct_culled"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(roff["direct_culled"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(ron["direct"].get<std::uint64_t>() + ron["direct_culled"].get<std::uint64_t>() +
                ron["direct_unoccluded"].get<std::uint64_t>(),
            roff["direct"].get<std::uint64_t>());
  EXPECT_EQ(roff["direct_unoccluded"].get<std::uint64_t>(), 0u);
  // Every receiver (patches but panes, and sensors) is counted on one path, with its rays.
  std::uint64_t receivers = 0, rays = 0;
  for (const char* path : {"traced", "culled", "open"}) {
    receivers += on.report["direct_receivers"][path]["receivers"].get<std::uint64_t>();
    rays += on.report["direct_receivers"][path]["rays"].get<std::uint64_t>();
  }
  EXPECT_EQ(rays, ron["direct"].get<std::uint64_t>());
  EXPECT_GT(on.report["direct_receivers"]["culled"]["receivers"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(off.report["direct_receivers"]["culled"]["receivers"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(off.report["direct_receivers"]["traced"]["receivers"].get<std::uint64_t>(), receivers);
  EXPECT_TRUE(on.report["openings"]["culling"].get<bool>());
  const MaterialState m = test::with_reflectance(on.model, 0.55);
  for (const int sky : {1, 12}) {
    const test::Solved a = test::solve(on.model, m, test::daylight(sky, 35, 170));
    const test::Solved b = test::solve(off.model, m, test::daylight(sky, 35, 170));
    ASSERT_EQ(a.symbolic.patch_radiosity.size(), b.symbolic.patch_radiosity.size());
    for (std::size_t i = 0; i < a.symbolic.patch_radiosity.size(); ++i)
      EXPECT_EQ(a.symbolic.patch_radiosity[i].luminance(),
                b.symbolic.patch_radiosity[i].luminance());
    for (std::size_t i = 0; i < a.symbolic.sensor_irradiance.size(); ++i)
      EXPECT_EQ(a.symbolic.sensor_irradiance[i].luminance(),
                b.symbolic.sensor_irradiance[i].luminance());
  }
}

}  // namespace
}  // namespace ca
