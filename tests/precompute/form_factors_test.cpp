#include "precompute/form_factors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tests/precompute/patch_grid.h"

namespace ca {
namespace {

using test::add_rectangle;
using test::PatchRange;
using test::total_form_factor;

const MaterialId kWall(0);
const MaterialId kGlass(1);

// Unit squares, closed-form values (Howell's catalogue of configuration factors).
constexpr double kParallelAtOne = 0.199825;
constexpr double kPerpendicularSharingEdge = 0.200044;

bool glazing(MaterialId m) { return m == kGlass; }

struct TwoSquares {
  PatchMesh mesh;
  PatchRange a, b;
};

// Square a at z = 0 facing up, square b at z = 1 facing down, cells × cells each.
TwoSquares parallel_squares(int cells, const Vec3& offset = {0, 0, 0}) {
  TwoSquares s;
  s.a = add_rectangle(s.mesh, offset, {1, 0, 0}, {0, 1, 0}, cells, cells, kWall);
  s.b = add_rectangle(s.mesh, offset + Vec3(0, 0, 1), {0, 1, 0}, {1, 0, 0}, cells, cells, kWall);
  return s;
}

// Floor a (z = 0, facing up) and wall b (x = 0, facing +x) sharing the edge x = z = 0.
TwoSquares perpendicular_squares(int cells) {
  TwoSquares s;
  s.a = add_rectangle(s.mesh, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, cells, cells, kWall);
  s.b = add_rectangle(s.mesh, {0, 0, 0}, {0, 1, 0}, {0, 0, 1}, cells, cells, kWall);
  return s;
}

std::vector<FormFactorRow> rows_of(const PatchMesh& mesh, int rays, int threads = 0) {
  const RayDevice device;
  const RayScene scene(device, mesh, glazing);
  FormFactorOptions options;
  options.rays_per_patch = rays;
  options.threads = threads;
  return compute_form_factors(scene, mesh, options);
}

double relative_error(double value, double reference) {
  return std::abs(value - reference) / reference;
}

TEST(FormFactor, ParallelSquaresMatchAnalytic) {
  const TwoSquares s = parallel_squares(10);
  const auto rows = rows_of(s.mesh, FormFactorOptions{}.rays_per_patch);
  EXPECT_LT(relative_error(total_form_factor(s.mesh, rows, s.a, s.b), kParallelAtOne), 0.01);
  // Reciprocity: equal areas, so F_ab = F_ba.
  EXPECT_LT(relative_error(total_form_factor(s.mesh, rows, s.b, s.a), kParallelAtOne), 0.01);
}

TEST(FormFactor, PerpendicularSquaresMatchAnalytic) {
  const TwoSquares s = perpendicular_squares(10);
  const auto rows = rows_of(s.mesh, FormFactorOptions{}.rays_per_patch);
  EXPECT_LT(relative_error(total_form_factor(s.mesh, rows, s.a, s.b), kPerpendicularSharingEdge),
            0.01);
}

TEST(FormFactor, ErrorFallsAsRaysGrow) {
  const TwoSquares s = parallel_squares(6);
  std::printf("  rays   F(parallel)   rel. error\n");
  double error64 = 0, error4096 = 0;
  for (int n : {16, 64, 256, 1024, 4096}) {
    const double f = total_form_factor(s.mesh, rows_of(s.mesh, n), s.a, s.b);
    const double e = relative_error(f, kParallelAtOne);
    std::printf("  %5d  %.6f   %.2e\n", n, f, e);
    if (n == 64) error64 = e;
    if (n == 4096) error4096 = e;
  }
  EXPECT_LT(error4096, error64);
  EXPECT_LT(error4096, 2e-3);
}

TEST(FormFactor, RowsAreSortedWithUniqueKeysAndAccountForEveryRay) {
  const TwoSquares s = perpendicular_squares(4);
  for (const FormFactorRow& row : rows_of(s.mesh, 64)) {
    for (std::size_t k = 1; k < row.entries.size(); ++k) {
      const auto& prev = row.entries[k - 1];
      const auto& cur = row.entries[k];
      EXPECT_TRUE(prev.patch < cur.patch ||
                  (prev.patch == cur.patch && prev.glazing < cur.glazing));
    }
    EXPECT_NEAR(row.sum() + row.escaped_fraction() + row.back_hit_fraction(), 1.0, 1e-12);
    EXPECT_EQ(row.rays, 64u);
  }
}

// A 3 × 3 m glazing pane at z = 0.5 between the parallel squares.
void add_pane(PatchMesh& mesh, double z, bool facing_up) {
  if (facing_up) {
    add_rectangle(mesh, {-1, -1, z}, {3, 0, 0}, {0, 3, 0}, 3, 3, kGlass);
  } else {
    add_rectangle(mesh, {-1, -1, z}, {0, 3, 0}, {3, 0, 0}, 3, 3, kGlass);
  }
}

double with_crossings(const PatchMesh& mesh, const std::vector<FormFactorRow>& rows,
                      const TwoSquares& s, std::uint32_t crossings) {
  return total_form_factor(mesh, rows, s.a, s.b, [&](const GlazingSymbol& g) {
    return g.crossings_of(kGlass) == crossings && g.total_crossings() == crossings ? 1.0 : 0.0;
  });
}

TEST(FormFactor, GlazingPaneKeepsFormFactorWithOneCrossing) {
  TwoSquares s = parallel_squares(8);
  const auto clear_rows = rows_of(s.mesh, 256);
  const double clear = total_form_factor(s.mesh, clear_rows, s.a, s.b);
  add_pane(s.mesh, 0.5, true);
  const auto rows = rows_of(s.mesh, 256);
  EXPECT_NEAR(with_crossings(s.mesh, rows, s, 1), clear, 1e-12);
  EXPECT_EQ(with_crossings(s.mesh, rows, s, 0), 0.0);
  // The same rays escape; most of those past b crossed the pane (grazing ones pass beside).
  double escaped_through_glass = 0;
  for (PatchId::Value i = s.a.begin; i < s.a.end; ++i) {
    EXPECT_NEAR(rows[i].escaped_fraction(), clear_rows[i].escaped_fraction(), 1e-12);
    for (const EscapeEntry& e : rows[i].escapes) {
      EXPECT_LE(e.glazing.total_crossings(), 1u);
      if (e.glazing.crossings_of(kGlass) == 1) escaped_through_glass += e.fraction;
    }
  }
  EXPECT_GT(escaped_through_glass / (s.a.end - s.a.begin), 0.5);
}

TEST(FormFactor, TwoPanesGiveTwoCrossings) {
  TwoSquares s = parallel_squares(8);
  const double clear = total_form_factor(s.mesh, rows_of(s.mesh, 256), s.a, s.b);
  add_pane(s.mesh, 0.4, true);
  add_pane(s.mesh, 0.6, false);
  const auto rows = rows_of(s.mesh, 256);
  EXPECT_NEAR(with_crossings(s.mesh, rows, s, 2), clear, 1e-12);
  EXPECT_EQ(with_crossings(s.mesh, rows, s, 1), 0.0);
  const double tau = 0.8;
  const double transmitted = total_form_factor(s.mesh, rows, s.a, s.b, [&](const GlazingSymbol& g) {
    return g.evaluate([&](MaterialId) { return tau; });
  });
  EXPECT_NEAR(transmitted, tau * tau * clear, 1e-12);
}

// The inside of a unit cube: every face's normal points inwards.
PatchMesh closed_cube(int cells, bool flip_top = false) {
  PatchMesh m;
  add_rectangle(m, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, cells, cells, kWall);  // z = 0, +z
  if (flip_top) {
    add_rectangle(m, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}, cells, cells, kWall);  // +z: outwards
  } else {
    add_rectangle(m, {0, 0, 1}, {0, 1, 0}, {1, 0, 0}, cells, cells, kWall);  // z = 1, -z
  }
  add_rectangle(m, {0, 0, 0}, {0, 1, 0}, {0, 0, 1}, cells, cells, kWall);  // x = 0, +x
  add_rectangle(m, {1, 0, 0}, {0, 0, 1}, {0, 1, 0}, cells, cells, kWall);  // x = 1, -x
  add_rectangle(m, {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, cells, cells, kWall);  // y = 0, +y
  add_rectangle(m, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, cells, cells, kWall);  // y = 1, -y
  return m;
}

TEST(FormFactor, ClosedCubeRowsSumToOne) {
  const PatchMesh mesh = closed_cube(4);
  const auto rows = rows_of(mesh, 256);
  for (const FormFactorRow& row : rows) {
    EXPECT_NEAR(row.sum(), 1.0, 1e-12);
    EXPECT_TRUE(row.escapes.empty());
    EXPECT_EQ(row.back_hits, 0u);
  }
  const FormFactorSummary summary = summarize(rows);
  EXPECT_EQ(summary.rays, 256u * mesh.size());
  EXPECT_EQ(summary.back_hits, 0u);
}

TEST(FormFactor, FlippedFaceShowsAsBackHits) {
  const PatchMesh mesh = closed_cube(2, /*flip_top=*/true);
  const FormFactorSummary summary = summarize(rows_of(mesh, 64));
  EXPECT_GT(summary.back_hits, 0u);
  EXPECT_GT(summary.patches_with_back_hits, 0u);
}

// Two facing triangles: the same seeds at the origin and 500 km away.
PatchMesh two_triangles(const Vec3& offset) {
  PatchMesh m;
  m.vertices = {offset + Vec3(0, 0, 0),   offset + Vec3(1, 0, 0),   offset + Vec3(0, 1, 0),
                offset + Vec3(0, 0, 0.5), offset + Vec3(0, 1, 0.5), offset + Vec3(1, 0, 0.5)};
  for (int t = 0; t < 2; ++t) {
    Patch p;
    const auto base = static_cast<VertexId::Value>(3 * t);
    p.vertices = {VertexId(base), VertexId(base + 1), VertexId(base + 2)};
    p.material = kWall;
    p.face = FaceId(static_cast<FaceId::Value>(t));
    p.area = 0.5;
    p.normal = t == 0 ? Vec3(0, 0, 1) : Vec3(0, 0, -1);
    p.centroid = (m.vertices[base] + m.vertices[base + 1] + m.vertices[base + 2]) / 3.0;
    m.patches.push_back(p);
  }
  return m;
}

TEST(FormFactor, FarFromOriginGivesSameFormFactors) {
  const auto near = rows_of(two_triangles({0, 0, 0}), 4096);
  const auto far = rows_of(two_triangles({512345.678, -487654.321, 1234.5}), 4096);
  ASSERT_EQ(near.size(), 2u);
  ASSERT_EQ(far.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(near[i].entries.size(), 1u);
    ASSERT_EQ(far[i].entries.size(), 1u);
    EXPECT_GT(near[i].entries[0].value, 0.2);  // the two see each other a lot at 0.5 m
    EXPECT_NEAR(far[i].entries[0].value, near[i].entries[0].value, 1e-6);
    EXPECT_NEAR(far[i].escaped_fraction(), near[i].escaped_fraction(), 1e-6);
    EXPECT_EQ(far[i].back_hits, 0u);
  }
}

TEST(FormFactor, RowsDoNotDependOnThreadCount) {
  TwoSquares s = parallel_squares(6);
  add_pane(s.mesh, 0.5, true);
  const auto one = rows_of(s.mesh, 128, 1);
  const auto two = rows_of(s.mesh, 128, 2);
  EXPECT_TRUE(one == two);
}

TEST(FormFactor, RangeRowsEqualFullRows) {
  const TwoSquares s = perpendicular_squares(3);
  const RayDevice device;
  const RayScene scene(device, s.mesh, glazing);
  const FormFactorOptions options;
  const auto all = compute_form_factors(scene, s.mesh, options);
  const auto part = compute_form_factors(scene, s.mesh, PatchId(5), PatchId(11), options);
  ASSERT_EQ(part.size(), 6u);
  for (std::size_t k = 0; k < part.size(); ++k) EXPECT_TRUE(part[k] == all[5 + k]);
}

TEST(FormFactor, DifferentSeedsGiveDifferentSamples) {
  const TwoSquares s = parallel_squares(2);
  const RayDevice device;
  const RayScene scene(device, s.mesh, glazing);
  const FormFactorRow r1 = form_factor_row(scene, s.mesh, PatchId(0), 64, 1);
  const FormFactorRow r2 = form_factor_row(scene, s.mesh, PatchId(0), 64, 2);
  EXPECT_FALSE(r1 == r2);
  EXPECT_TRUE(r1 == form_factor_row(scene, s.mesh, PatchId(0), 64, 1));
}

}  // namespace
}  // namespace ca
