// Calculation grids: their expansion from scene.json into sensors, bad input, and the numbers
// ca-eval --grids writes (common/scene/grids.h, common/evaluation/grid_stats.h).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>

#include "common/evaluation/grid_stats.h"
#include "common/file/csv_output.h"
#include "common/file/model_file.h"
#include "common/scene/scene.h"

namespace ca {
namespace {

namespace fs = std::filesystem;

// A 5 x 4 m floor (y up: model x and z horizontal) of material "wall".
constexpr const char* kFloorObj =
    "mtllib room.mtl\n"
    "v 0 0 0\n"
    "v 5 0 0\n"
    "v 5 0 4\n"
    "v 0 0 4\n"
    "usemtl wall\n"
    "f 1 4 3 2\n";
constexpr const char* kWallMtl = "newmtl wall\nKd 0.5 0.5 0.5\n";

class GridScene : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("ca_grids_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "room.obj") << kFloorObj;
    std::ofstream(dir_ / "room.mtl") << kWallMtl;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // scene.json: the geometry on line 2, `body` from line 3 on.
  Scene load(const std::string& body) const {
    std::ofstream(dir_ / "scene.json") << "{\n\"geometry\": \"room.obj\",\n" << body << "\n}\n";
    return load_scene(dir_ / "scene.json");
  }
  void expect_error(const std::string& body, std::initializer_list<std::string> parts) const {
    try {
      load(body);
      ADD_FAILURE() << "loaded without an error";
    } catch (const InputError& e) {
      for (const std::string& p : parts)
        EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    }
  }

  fs::path dir_;
};

void expect_near(const Vec3& a, const Vec3& b) {
  EXPECT_NEAR(a.x, b.x, 1e-12);
  EXPECT_NEAR(a.y, b.y, 1e-12);
  EXPECT_NEAR(a.z, b.z, 1e-12);
}

const Sensor& sensor_named(const Scene& s, const std::string& name) {
  for (const Sensor& x : s.sensors)
    if (x.name == name) return x;
  throw std::runtime_error("no sensor " + name);
}

TEST_F(GridScene, BoxWithoutBorderPutsPointsAtTheCellCentres) {
  const Scene s = load(
      "\"grids\": [{\"name\": \"plane\", \"min\": [0, 0], \"max\": [5, 4], \"height\": 0.85,\n"
      "  \"spacing\": 0.5, \"border\": 0}]");
  ASSERT_EQ(s.grids.size(), 1u);
  const Grid& g = s.grids[0];
  EXPECT_EQ(g.columns, 10);
  EXPECT_EQ(g.rows, 8);
  ASSERT_EQ(s.sensors.size(), 80u);
  EXPECT_EQ(g.first_sensor, 0u);
  expect_near(sensor_named(s, "plane[0,0]").position, model_to_world_point(s, {0.25, 0.85, 0.25}));
  expect_near(sensor_named(s, "plane[9,7]").position, model_to_world_point(s, {4.75, 0.85, 3.75}));
  expect_near(sensor_named(s, "plane[3,5]").position, model_to_world_point(s, {1.75, 0.85, 2.75}));
  // Row-major from the first sensor: (i, j) at first_sensor + j * columns + i.
  EXPECT_EQ(s.sensors[5 * 10 + 3].name, "plane[3,5]");
  expect_near(s.sensors[0].normal, {0, 0, 1});
}

TEST_F(GridScene, DefaultBorderAndASpacingThatDoesNotDivideGiveEqualSmallerCells) {
  // 5 x 4 less 0.5 m each side: 4 x 3 m; 0.6 m asks for 7 x 5 cells of 0.571 x 0.6 m.
  const Scene s = load(
      "\"sensors\": [{\"name\": \"desk\", \"position\": [1, 0.8, 1]}],\n"
      "\"grids\": [{\"name\": \"task\", \"min\": [0, 0], \"max\": [5, 4], \"height\": 0.8,\n"
      "  \"spacing\": 0.6}]");
  const Grid& g = s.grids.at(0);
  EXPECT_EQ(g.columns, 7);
  EXPECT_EQ(g.rows, 5);
  ASSERT_EQ(s.sensors.size(), 1u + 35u);
  EXPECT_EQ(s.sensors[0].name, "desk");  // the listed sensors come first
  EXPECT_EQ(g.first_sensor, 1u);
  const double cell = 4.0 / 7;
  expect_near(sensor_named(s, "task[0,0]").position,
              model_to_world_point(s, {0.5 + cell / 2, 0.8, 0.5 + 0.3}));
  expect_near(sensor_named(s, "task[6,4]").position,
              model_to_world_point(s, {4.5 - cell / 2, 0.8, 3.5 - 0.3}));
}

TEST_F(GridScene, TiltedRectangleFollowsItsCornersAndFacesUp) {
  // 2 m along x, 1 m up a 30 degree slope (model y up), 0.25 m border.
  const double c = std::cos(30 * kDegree), sn = std::sin(30 * kDegree);
  std::ostringstream body;
  body.precision(17);
  body << "\"grids\": [{\"name\": \"slope\", \"corners\": [[1, 1, 3], [3, 1, 3], [3, " << 1 + sn
       << ", " << 3 - c << "], [1, " << 1 + sn << ", " << 3 - c
       << "]],\n  \"spacing\": 0.5, \"border\": 0.25}]";
  const Scene s = load(body.str());
  const Grid& g = s.grids.at(0);
  EXPECT_EQ(g.columns, 3);  // 1.5 m
  EXPECT_EQ(g.rows, 1);     // 0.5 m
  ASSERT_EQ(s.sensors.size(), 3u);
  const Vec3 u(1, 0, 0), v(0, sn, -c);  // model directions along the edges
  const Vec3 origin = Vec3(1, 1, 3) + 0.25 * u + 0.25 * v;
  for (int i = 0; i < 3; ++i) {
    expect_near(sensor_named(s, "slope[" + std::to_string(i) + ",0]").position,
                model_to_world_point(s, origin + (0.25 + 0.5 * i) * u + 0.25 * v));
  }
  expect_near(s.sensors[0].normal, model_to_world_direction(s, glm::cross(u, v)));
  EXPECT_GT(s.sensors[0].normal.z, 0);
}

TEST_F(GridScene, VerticalGridTakesItsGivenNormal) {
  const Scene s = load(
      "\"grids\": [{\"name\": \"wall\", \"corners\": [[0, 0, 4], [5, 0, 4], [5, 3, 4], [0, 3, "
      "4]],\n"
      "  \"spacing\": 1, \"border\": 0, \"normal\": [0, 0, -1]}]");
  EXPECT_EQ(s.sensors.size(), 15u);
  expect_near(s.sensors[0].normal, model_to_world_direction(s, {0, 0, -1}));
}

TEST_F(GridScene, BadInputNamesTheLineAndWhatIsWrong) {
  const std::string box = "\"min\": [0, 0], \"max\": [5, 4], \"height\": 0.85";
  expect_error("\"grids\": [{\"name\": \"g\", " + box + ",\n \"spacing\": 0}]",
               {"scene.json:4:", "grid \"g\"", "\"spacing\" must be a positive length"});
  expect_error("\"grids\": [{\"name\": \"g\", " + box + ", \"spacing\": 0.5,\n \"border\": 2}]",
               {"scene.json:4:", "border of 2 m", "leaves nothing of the 5 x 4 m plane"});
  expect_error("\"grids\": [{\"name\": \"g\", " + box + ", \"spacing\": 0.5,\n \"border\": -1}]",
               {"scene.json:4:", "\"border\" must be 0 or more"});
  expect_error(
      "\"grids\": [{\"name\": \"g\", \"spacing\": 0.5,\n"
      "  \"corners\": [[0, 1, 0], [5, 1, 0], [5, 1.3, 4], [0, 1, 4]]}]",
      {"scene.json:4:", "\"corners\"", "not planar", "0.3 m off the plane"});
  expect_error(
      "\"grids\": [{\"name\": \"g\", \"spacing\": 0.5,\n"
      "  \"corners\": [[0, 1, 0], [5, 1, 0], [6, 1, 4], [1, 1, 4]]}]",
      {"scene.json:4:", "not a rectangle"});
  expect_error(
      "\"grids\": [{\"name\": \"g\", \"spacing\": 0.5,\n"
      "  \"corners\": [[0, 0, 4], [5, 0, 4], [5, 3, 4], [0, 3, 4]]}]",
      {"scene.json:3:", "vertical", "\"normal\""});
  expect_error("\"grids\": [{\"name\": \"g\", " + box + ",\n \"spaceing\": 0.5}]",
               {"scene.json:4:", "unknown field \"spaceing\"", "did you mean \"spacing\""});
  expect_error(
      "\"grids\": [{\"name\": \"g\", \"spacing\": 0.5, \"height\": 1,\n"
      " \"corners\": [[0, 1, 0], [5, 1, 0], [5, 1, 4], [0, 1, 4]]}]",
      {"scene.json:3:", "give either \"corners\" or"});
  expect_error("\"grids\": [{\"name\": \"a[1]\", " + box + ", \"spacing\": 0.5}]",
               {"scene.json:3:", "must not contain"});
  expect_error("\"sensors\": [{\"name\": \"g[1,2]\", \"position\": [1, 1, 1]}]",
               {"scene.json:3:", "\"g[1,2]\"", "kept for the points of \"grids\""});
  expect_error("\"grids\": [{\"name\": \"g\", " + box +
                   ", \"spacing\": 0.5},\n"
                   " {\"name\": \"g\", " +
                   box + ", \"spacing\": 1}]",
               {"scene.json:4:", "grid \"g\" is named twice"});
}

TEST(GridPointName, RoundTripsAndRejectsOtherNames) {
  EXPECT_EQ(grid_point_name("desk", 3, 12), "desk[3,12]");
  const std::optional<GridPointName> p = parse_grid_point_name("desk[3,12]");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->grid, "desk");
  EXPECT_EQ(p->i, 3);
  EXPECT_EQ(p->j, 12);
  for (const char* other : {"desk", "desk[3]", "[1,2]", "d[-1,2]", "d[1,2", "d[1, 2]", "d[a,2]"})
    EXPECT_FALSE(parse_grid_point_name(other)) << other;
}

// ---- the numbers ----

Model model_with_sensors(std::initializer_list<std::string> names) {
  Model m;
  m.scene_file = "scene.json";
  for (const std::string& n : names) m.sensors.push_back({n, {}, {0, 0, 1}});
  return m;
}

TEST(GridStats, GridsAreFoundAgainFromSensorNames) {
  const Model m = model_with_sensors(
      {"desk-1", "b[0,0]", "b[1,0]", "a[1,0]", "a[0,0]", "b[0,1]", "a[0,1]", "b[1,1]", "a[1,1]"});
  const std::vector<ModelGrid> g = model_grids(m);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].name, "b");  // in the order of their first point
  EXPECT_EQ(g[0].columns, 2);
  EXPECT_EQ(g[0].rows, 2);
  EXPECT_EQ(g[0].sensors, (std::vector<std::size_t>{1, 2, 5, 7}));
  EXPECT_EQ(g[1].sensors, (std::vector<std::size_t>{4, 3, 6, 8}));
  EXPECT_TRUE(model_grids(model_with_sensors({"desk"})).empty());
}

TEST(GridStats, IncompleteGridIsAnError) {
  try {
    model_grids(model_with_sensors({"a[0,0]", "a[1,1]", "a[0,1]"}));
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("grid \"a\" of 2 x 2 points lacks \"a[1,0]\""),
              std::string::npos)
        << e.what();
  }
}

TEST(GridStats, MeanUniformityTargetShareAndDaylightFactorByHand) {
  ModelGrid g{"g", 3, 2, {5, 4, 3, 2, 1, 0}};  // cell (i, j) reads sensor 5 - (3j + i)
  const std::vector<double> e = {100, 200, 300, 400, 500, 600};
  const std::vector<double> df = {1, 2, 3, 4, 5, 7};
  const GridStats s = grid_stats(g, e, 300, df);
  EXPECT_DOUBLE_EQ(s.mean_lx, 350);
  EXPECT_DOUBLE_EQ(s.min_lx, 100);
  EXPECT_DOUBLE_EQ(s.max_lx, 600);
  EXPECT_DOUBLE_EQ(s.uniformity, 100.0 / 350);
  EXPECT_DOUBLE_EQ(s.points_at_target, 4.0 / 6);  // 300 counts: at or above
  EXPECT_DOUBLE_EQ(*s.df_mean_pct, 22.0 / 6);
  EXPECT_DOUBLE_EQ(*s.df_median_pct, 3.5);  // even count: mean of the middle two
  EXPECT_FALSE(grid_stats(g, e, 300, {}).df_mean_pct);
  const GridStats odd = grid_stats({"o", 3, 1, {0, 1, 5}}, e, 300, df);
  EXPECT_DOUBLE_EQ(*odd.df_median_pct, 2);
}

TEST(GridStats, AreaShareOfALinearFieldIsItsAnalyticFraction) {
  // E = 100 s lx along the columns, s the position in cells (centres at k + 0.5): the plane
  // is s in [0, 8]; E >= 300 for s >= 3, 5/8 of it; >= 420 for s >= 4.2, 0.475 of it.
  constexpr int kColumns = 8, kRows = 3;
  std::vector<double> v;
  for (int j = 0; j < kRows; ++j)
    for (int i = 0; i < kColumns; ++i) v.push_back(100 * (i + 0.5));
  EXPECT_DOUBLE_EQ(area_share_at_or_above(v, kColumns, kRows, 300), 5.0 / 8);
  // 16 samples a cell: the share is exact to a sixteenth of a cell.
  EXPECT_NEAR(area_share_at_or_above(v, kColumns, kRows, 420), 3.8 / 8, 1.0 / (16 * kColumns));
  // The edge half cells are extended linearly: below the first centre's 50 lx too.
  EXPECT_DOUBLE_EQ(area_share_at_or_above(v, kColumns, kRows, 25), 1 - 0.25 / 8);
  // One row or column: constant across it.
  EXPECT_DOUBLE_EQ(area_share_at_or_above({100, 500}, 1, 2, 300), 0.5);
  EXPECT_DOUBLE_EQ(area_share_at_or_above({100}, 1, 1, 100), 1);
  EXPECT_DOUBLE_EQ(area_share_at_or_above({100}, 1, 1, 101), 0);
}

TEST(GridStats, CsvHasOneRowPerGridAndEmptyDaylightFactorWithoutOvercastSky) {
  const fs::path path =
      fs::temp_directory_path() / ("ca_grids_test_" + std::to_string(::getpid()) + ".csv");
  GridStats a;
  a.name = "desk, north";
  a.columns = 2;
  a.rows = 1;
  a.mean_lx = 400;
  a.min_lx = 100;
  a.max_lx = 700;
  a.uniformity = 0.25;
  a.target_lx = 300;
  a.points_at_target = 0.5;
  a.area_at_target = 0.625;
  GridStats b = a;
  b.name = "b";
  b.df_mean_pct = 4;
  b.df_median_pct = 3.5;
  write_grid_csv(path, {a, b});
  std::ifstream in(path);
  std::string header, row_a, row_b;
  std::getline(in, header);
  std::getline(in, row_a);
  std::getline(in, row_b);
  fs::remove(path);
  EXPECT_EQ(header,
            "grid,columns,rows,points,E_mean_lx,E_min_lx,E_max_lx,U0,target_lx,"
            "points_at_target_pct,area_at_target_pct,DF_mean_pct,DF_median_pct");
  EXPECT_EQ(row_a, "\"desk, north\",2,1,2,400,100,700,0.250000,300,50,62.5,,");
  EXPECT_EQ(row_b, "b,2,1,2,400,100,700,0.250000,300,50,62.5,4,3.5");
}

// On the window room (tests/common/grid-window-room.json, precomputed by the CTest fixture
// grids.precompute_window_room), with a 3000 lm lamp on: the daylight factor at grid points
// against sensors placed at the same points, and the grid's numbers against a hand computation
// from its points. Run by CTest as grids.WindowRoom (it needs the fixture's file), hence
// disabled in the plain run.
TEST(GridWindowRoom, DISABLED_DaylightFactorMatchesSensorsAndNumbersMatchPoints) {
  const Model model = read_model(std::string(CA_BINARY_DIR) + "/grid-window-room.h5");
  const MaterialState materials = MaterialState::defaults(model);
  Daylight overcast;
  overcast.sky_type = 1;
  overcast.sun = false;
  const LightState light = make_light_state(model, overcast, materials);
  const Evaluation e = evaluate(model, materials, light);
  const std::vector<GridStats> stats =
      evaluate_grids(model, materials, overcast, light, e, {}, 300);
  ASSERT_EQ(stats.size(), 1u);
  // The daylight alone: the same light with the lamp off.
  LightState daylight_only = light;
  for (std::size_t k = 0; k < model.equations.lights.size(); ++k)
    if (model.equations.lights[k].kind == LightKind::PointLight) daylight_only.light_values[k] = {};
  const Evaluation sky = evaluate(model, materials, daylight_only);
  auto lux = [&](const Evaluation& from, const std::string& name) {
    for (std::size_t s = 0; s < model.sensors.size(); ++s)
      if (model.sensors[s].name == name) return from.sensor_irradiance[s].luminance();
    throw std::runtime_error("no sensor " + name);
  };
  auto df = [&](const std::string& name) {
    return 100 * lux(sky, name) / overcast.diffuse_horizontal_lx;
  };
  // Sensors at grid points: near the window, mid-room and in the back corner.
  for (const auto& [sensor, point] :
       {std::pair{"check-window", "plane[4,7]"}, std::pair{"check-middle", "plane[2,4]"},
        std::pair{"check-back", "plane[9,0]"}}) {
    std::printf("  %s DF %.3f %%, %s DF %.3f %%\n", sensor, df(sensor), point, df(point));
    EXPECT_NEAR(df(point) / df(sensor), 1, 0.05) << sensor;
  }
  // The numbers by hand from the 80 points: illuminance with the lamp, DF without it.
  std::vector<double> points, dfs;
  for (int j = 0; j < 8; ++j) {
    for (int i = 0; i < 10; ++i) {
      points.push_back(lux(e, grid_point_name("plane", i, j)));
      dfs.push_back(df(grid_point_name("plane", i, j)));
    }
  }
  double sum = 0, df_sum = 0;
  int at_target = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    sum += points[k];
    df_sum += dfs[k];
    at_target += points[k] >= 300 ? 1 : 0;
  }
  const double mean = sum / 80, lowest = *std::min_element(points.begin(), points.end());
  const GridStats& g = stats[0];
  std::printf("  %s\n", describe(g).c_str());
  EXPECT_NEAR(g.mean_lx, mean, 1e-9 * mean);
  EXPECT_NEAR(g.uniformity, lowest / mean, 1e-12);
  EXPECT_DOUBLE_EQ(g.points_at_target, at_target / 80.0);
  EXPECT_GT(at_target, 0);  // the target splits the plane: the share means something
  EXPECT_LT(at_target, 80);
  ASSERT_TRUE(g.df_mean_pct);
  EXPECT_GT(mean / 100, 1.1 * df_sum / 80);  // the lamp counts in E, so it would show in DF
  EXPECT_NEAR(*g.df_mean_pct, df_sum / 80, 1e-9 * df_sum);
  std::sort(dfs.begin(), dfs.end());
  EXPECT_NEAR(*g.df_median_pct, (dfs[39] + dfs[40]) / 2, 1e-9);
  // The validated split-flux grid (docs/validation.md): mean DF 3.99 % at finer settings.
  EXPECT_NEAR(*g.df_mean_pct, 3.99, 0.4);
}

}  // namespace
}  // namespace ca
