// The designer's window under a virtual X server: a scripted session opens the window room,
// selects the jamb by clicking it, makes it orange, changes the sky, unfolds the room,
// saves and reloads a variant, and writes screenshots, a colour card and a projector image.
// The pixels and readouts must change as the edits say.
#include <gtest/gtest.h>
#include <stb/stb_image.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "common/file/model_file.h"
#include "tests/viewer/viewer_test_support.h"
#include "viewer/camera.h"

namespace ca {
namespace {

namespace fs = std::filesystem;

constexpr int kW = 480, kH = 300;
const Vec3 kEye(2.5, -0.8, 2.4), kTarget(2.5, -3.4, 0.3);

struct Png {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
  explicit Png(const fs::path& path) {
    int channels = 0;
    unsigned char* data = stbi_load(path.c_str(), &width, &height, &channels, 3);
    if (!data) {
      ADD_FAILURE() << "cannot read " << path;
      return;
    }
    rgb.assign(data, data + 3 * std::size_t(width) * height);
    stbi_image_free(data);
  }
  const unsigned char* at(int x, int y) const { return &rgb[3 * (std::size_t(y) * width + x)]; }
};

// A visible centroid of a patch of `material` that projects onto a pixel away from edges.
glm::ivec2 pixel_of(const Model& m, const std::string& material, const Camera& camera) {
  for (std::uint32_t p = 0; p < m.patch_count(); ++p) {
    if (m.materials[m.patch_material[p]].name != material) continue;
    const auto px = camera.project(m.patch_centroid[p], kW, kH);
    if (px && px->x > 20 && px->y > 20 && px->x < kW - 20 && px->y < kH - 20)
      return glm::ivec2(*px);
  }
  ADD_FAILURE() << "no visible " << material;
  return {0, 0};
}

struct Session {
  // One folder per test process: CTest runs each TEST in its own process, maybe in parallel.
  fs::path dir =
      fs::path(CA_BINARY_DIR) / "test-output" / ("window-session-" + std::to_string(getpid()));
  std::string log;
  int exit_code = -1;
  glm::ivec2 jamb, floor, wall;
};

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const Session& run_session() {
  static Session s = [] {
    Session r;
    fs::remove_all(r.dir);
    fs::create_directories(r.dir);
    const ModelFile file(test::window_room_model());
    ViewRequest view;
    view.eye = kEye;
    view.target = kTarget;
    const Camera camera = make_camera(file.tables(), view, double(kW) / kH);
    r.jamb = pixel_of(file.tables(), "jamb", camera);
    r.floor = pixel_of(file.tables(), "floor", camera);
    r.wall = pixel_of(file.tables(), "wall", camera);
    std::ofstream cal(r.dir / "cal.json");
    cal << R"({"resolution": [320, 200], "intrinsics": {"fx": 300, "fy": 300, "cx": 159.5, "cy": 99.5},
      "pose": {"position": [2.5, -0.6, 2.5], "target": [2.5, -4.0, 1.2]}, "output": {"flux_lm": 3000}})";
    cal.close();
    std::ofstream script(r.dir / "session.txt");
    auto px = [](glm::ivec2 p) { return std::to_string(p.x) + " " + std::to_string(p.y); };
    script << "wait-loaded\nsize " << kW << "x" << kH << "\n"
           << "camera 2.5,-0.8,2.4 2.5,-3.4,0.3\n"
           << "screenshot before.png\n"
           << "readout " << px(r.wall) << "\n"
           << "select " << px(r.jamb) << "\n"
           << "colour #ff8800\n"
           << "screenshot orange.png\n"
           << "readout " << px(r.wall) << "\n"
           << "readout " << px(r.floor) << "\n"
           << "variant-save orange.json\n"
           << "sky 1\nsun off\n"
           << "readout " << px(r.floor) << "\n"
           << "unfold 1\n"
           << "screenshot unfolded.png\n"
           << "readout " << kW / 2 << " " << kH / 2 << "\n"
           << "undo\nundo\nundo\n"
           << "variant-load orange.json\n"
           << "view perspective\ncamera 2.5,-0.8,2.4 2.5,-3.4,0.3\n"
           << "readout " << px(r.floor) << "\n"
           << "sky 12\ndate 2026-06-21\ntime 16:00\n"
           << "readout " << px(r.floor) << "\n"
           << "window-screenshot window.png\n"
           << "colour-card card.pdf card.png room=1\n"
           << "projector cal.json projector.png mask=projector-mask.png\n"
           << "quit\n";
    script.close();
    const std::string command =
        "cd " + r.dir.string() + " && xvfb-run -a -s '-screen 0 1400x900x24' " CA_VIEW_BINARY " " +
        test::window_room_model().string() + " --size 1100x700 --script session.txt > log.txt 2>&1";
    const int status = std::system(command.c_str());
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.log = read_file(r.dir / "log.txt");
    return r;
  }();
  return s;
}

struct Reading {
  std::string material;
  double illuminance = 0;
  Rgb radiosity;
};

// Every "readout X Y: ..." line, in order.
std::vector<Reading> readouts(const std::string& log) {
  std::vector<Reading> out;
  const std::regex line(
      R"(readout \d+ \d+: patch \d+ material (\S+) luminance \S+ cd/m2 illuminance (\S+) lx radiosity ([^,]+),([^,]+),(\S+) lm/m2)");
  for (auto it = std::sregex_iterator(log.begin(), log.end(), line); it != std::sregex_iterator();
       ++it)
    out.push_back(
        {(*it)[1].str(), std::stod((*it)[2].str()),
         Rgb(std::stod((*it)[3].str()), std::stod((*it)[4].str()), std::stod((*it)[5].str()))});
  return out;
}

bool xvfb_available() { return std::system("command -v xvfb-run > /dev/null 2>&1") == 0; }

TEST(WindowSession, ScriptRunsInTheWindowToTheEnd) {
  if (!xvfb_available()) GTEST_SKIP() << "xvfb-run is not installed";
  const Session& s = run_session();
  ASSERT_EQ(s.exit_code, 0) << s.log;
  EXPECT_NE(s.log.find("material jamb"), std::string::npos) << "the click selects the jamb\n"
                                                            << s.log;
}

TEST(WindowSession, OrangeJambPixelsTurnOrange) {
  if (!xvfb_available()) GTEST_SKIP() << "xvfb-run is not installed";
  const Session& s = run_session();
  const Png before(s.dir / "before.png"), after(s.dir / "orange.png");
  ASSERT_EQ(after.width, kW);
  const unsigned char* b = before.at(s.jamb.x, s.jamb.y);
  const unsigned char* a = after.at(s.jamb.x, s.jamb.y);
  // The scene's jamb is a deep red (g/r ≈ 0.4 encoded as perceived in the room's warm
  // light); #ff8800 is orange (g/r ≈ 0.5+).
  EXPECT_LT(double(b[1]) / b[0], 0.5);
  EXPECT_GT(double(a[1]) / a[0], double(b[1]) / b[0] + 0.1);
  EXPECT_GT(a[0], 120);
}

TEST(WindowSession, TheOrangeJambWarmsTheWall) {
  if (!xvfb_available()) GTEST_SKIP() << "xvfb-run is not installed";
  const auto r = readouts(run_session().log);
  ASSERT_EQ(r.size(), 7u) << run_session().log;
  ASSERT_EQ(r[0].material, "wall");
  // The red jamb (0.6, 0.08, 0.05) becomes #ff8800 (1, 0.25, 0): more red and green, no blue
  // reflected onto the wall.
  EXPECT_GT(r[1].radiosity.r / r[1].radiosity.b, r[0].radiosity.r / r[0].radiosity.b * (1 + 1e-4));
  EXPECT_GT(r[1].radiosity.g, r[0].radiosity.g);
}

TEST(WindowSession, OvercastWithoutSunDimsTheFloorAndTheVariantBringsItBack) {
  if (!xvfb_available()) GTEST_SKIP() << "xvfb-run is not installed";
  const auto r = readouts(run_session().log);
  ASSERT_EQ(r.size(), 7u) << run_session().log;
  EXPECT_EQ(r[2].material, "floor");
  EXPECT_LT(r[3].illuminance, 0.7 * r[2].illuminance) << "sky 1 without the sun";
  EXPECT_EQ(r[4].material, "floor") << "the unfolded room has its floor in the middle";
  EXPECT_NEAR(r[5].illuminance, r[2].illuminance, 1e-3 * r[2].illuminance)
      << "the saved variant restores the light";
  // A June afternoon under the clear sky: the sun is higher than at the March noon but further
  // west; the floor point is lit differently, and still by daylight.
  EXPECT_GT(r[6].illuminance, 0);
  EXPECT_NE(r[6].illuminance, r[5].illuminance);
}

TEST(WindowSession, UnfoldedViewDiffersAndWindowScreenshotHasTheWindowSize) {
  if (!xvfb_available()) GTEST_SKIP() << "xvfb-run is not installed";
  const Session& s = run_session();
  const Png orange(s.dir / "orange.png"), unfolded(s.dir / "unfolded.png"),
      window(s.dir / "window.png");
  ASSERT_EQ(unfolded.width, kW);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < orange.rgb.size(); ++i)
    differ += std::abs(int(orange.rgb[i]) - int(unfolded.rgb[i])) > 30;
  EXPECT_GT(differ, orange.rgb.size() / 10);
  EXPECT_EQ(window.width, 1100);
  EXPECT_EQ(window.height, 700);
}

TEST(WindowSession, ColourCardAndProjectorImageAreWritten) {
  if (!xvfb_available()) GTEST_SKIP() << "xvfb-run is not installed";
  const Session& s = run_session();
  EXPECT_EQ(read_file(s.dir / "card.pdf").substr(0, 5), "%PDF-");
  const Png card(s.dir / "card.png"), projector(s.dir / "projector.png"),
      mask(s.dir / "projector-mask.png");
  EXPECT_GT(card.width, 1000);
  EXPECT_EQ(projector.width, 320);
  EXPECT_EQ(projector.height, 200);
  EXPECT_EQ(mask.width, 320);
  EXPECT_NE(s.log.find("projector projector.png (320x200)"), std::string::npos) << s.log;
}

TEST(WindowSession, ProjectorOutputOpensFullScreenOnTheChosenMonitor) {
  if (!xvfb_available()) GTEST_SKIP() << "xvfb-run is not installed";
  const Session& s = run_session();  // for its folder and calibration
  std::ofstream(s.dir / "projector-session.txt")
      << "wait-loaded\nmaterial jamb #ff8800\nprint edited\nquit\n";
  auto run = [&](int monitor) {
    const std::string command =
        "cd " + s.dir.string() + " && xvfb-run -a -s '-screen 0 1024x768x24' " CA_VIEW_BINARY " " +
        test::window_room_model().string() + " --size 800x500 --script projector-session.txt" +
        " --projector cal.json --projector-monitor " + std::to_string(monitor) +
        " > projector-log.txt 2>&1";
    const int status = std::system(command.c_str());
    return std::pair{WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                     read_file(s.dir / "projector-log.txt")};
  };
  const auto [ok, log] = run(0);
  EXPECT_EQ(ok, 0) << log;
  EXPECT_NE(log.find("projector output on monitor 0 (screen, 1024x768)"), std::string::npos) << log;
  EXPECT_NE(log.find("edited"), std::string::npos) << log;
  const auto [bad, bad_log] = run(3);
  EXPECT_EQ(bad, 1);
  EXPECT_NE(bad_log.find("--projector-monitor: no monitor 3 (this display has 1)"),
            std::string::npos)
      << bad_log;
}

TEST(WindowSession, CalibrationModeShowsTheCrossHairOnTheProjector) {
  if (!xvfb_available()) GTEST_SKIP() << "xvfb-run is not installed";
  // Its own folder (not the scripted session's, which would run it first in this process).
  const fs::path dir =
      fs::path(CA_BINARY_DIR) / "test-output" / ("window-calibrate-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "cal.json")
      << R"({"resolution": [320, 200], "intrinsics": {"fx": 300, "fy": 300, "cx": 159.5, "cy": 99.5},
      "pose": {"position": [2.5, -0.6, 2.5], "target": [2.5, -4.0, 1.2]}, "output": {"flux_lm": 3000}})";
  std::ofstream(dir / "calibrate-session.txt") << "wait-loaded\nprint calibrating\nquit\n";
  auto run = [&](const std::string& flags) {
    const std::string command =
        "cd " + dir.string() + " && xvfb-run -a -s '-screen 0 1024x768x24' " CA_VIEW_BINARY " " +
        test::window_room_model().string() + " --size 800x500 --script calibrate-session.txt " +
        flags + " > calibrate-log.txt 2>&1";
    const int status = std::system(command.c_str());
    return std::pair{WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                     read_file(dir / "calibrate-log.txt")};
  };
  const auto [ok, log] =
      run("--calibrate-projector clicked.json --projector-monitor 0 --projector-resolution "
          "320x200 --flux-lm 3000");
  EXPECT_EQ(ok, 0) << log;
  EXPECT_NE(log.find("calibrating a 320x200 projector"), std::string::npos) << log;
  EXPECT_NE(log.find("calibrating\n"), std::string::npos) << log;
  // With a held lens: its resolution, the pose from 4 points.
  const auto [held, held_log] =
      run("--calibrate-projector clicked.json --projector-monitor 0 --calibration-lens cal.json "
          "--flux-lm 3000");
  EXPECT_EQ(held, 0) << held_log;
  EXPECT_NE(held_log.find("calibrating a 320x200 projector (lens held"), std::string::npos)
      << held_log;
  const auto [bad, bad_log] = run("--calibrate-projector clicked.json --projector-monitor 0");
  EXPECT_EQ(bad, 1);
  EXPECT_NE(bad_log.find("--calibrate-projector needs the projector's light output: --flux-lm N"),
            std::string::npos)
      << bad_log;
}

}  // namespace
}  // namespace ca
