#include "viewer/colour_card.h"

#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "common/base/error.h"
#include "common/colour/icc.h"
#include "common/file/model_file.h"
#include "tests/temp_files.h"
#include "tests/viewer/viewer_test_support.h"

// Static, so that another test file with its own stb_image can't clash with this one.
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>

namespace ca {
namespace {

std::filesystem::path out_dir() {
  const std::filesystem::path d =
      std::filesystem::path(CA_BINARY_DIR) / "test-output" / "colour-card";
  std::filesystem::create_directories(d);
  return d;
}

// Materials "grey" (18 %), "white", "glass" and "absent"; patches: grey ×2 (areas 1 and 3,
// radiosity 10π and 30π, irradiance 100 and 300 lx), white ×1, glass ×1; "absent" has none.
struct Hand {
  Model model;
  MaterialState materials;
  Evaluation eval;
};

Hand hand_made() {
  Hand h;
  Model& m = h.model;
  m.scene_file = "/somewhere/studio/scene.json";
  const auto add = [&](const std::string& name, MaterialKind kind, Rgb rho) {
    ModelMaterial mat;
    mat.name = name;
    mat.kind = kind;
    mat.reflectance = rho;
    mat.transmittance = kind == MaterialKind::Glazing ? 0.7 : 0;
    m.materials.push_back(mat);
  };
  add("grey", MaterialKind::Diffuse, Rgb::gray(0.18));
  add("white", MaterialKind::Diffuse, Rgb(1, 1, 1));
  add("glass", MaterialKind::Glazing, Rgb());
  add("absent", MaterialKind::Diffuse, Rgb(0.5, 0.2, 0.1));
  m.patch_material = {0, 0, 1, 2};
  m.patch_area = {1, 3, 2, 0.5};
  h.materials = MaterialState::defaults(m);
  h.eval.patch_radiosity = {Rgb::gray(10 * kPi), Rgb::gray(30 * kPi), Rgb::gray(50 * kPi), Rgb()};
  h.eval.patch_irradiance = {Rgb::gray(100), Rgb::gray(300), Rgb::gray(400), Rgb::gray(1000)};
  return h;
}

// The photographic display at `ev`.
DisplayMapping photographic(double ev) {
  DisplayMapping d;
  d.mode = DisplayMode::Photographic;
  d.ev = ev;
  return d;
}

ColourCardData card_of(const Hand& h, const std::vector<PatchId>* room = nullptr, double ev = 0) {
  return make_colour_card_data(h.model, h.materials, h.eval, room, Daylight{}, photographic(ev));
}

const CardMaterial* find(const ColourCardData& d, const std::string& name) {
  for (const CardMaterial& m : d.materials)
    if (m.name == name) return &m;
  return nullptr;
}

// A card with n made-up materials, for the layout and page counts.
ColourCardData many_materials(std::size_t n) {
  ColourCardData d;
  d.title = "many";
  d.daylight = "test light";
  d.room = "whole model";
  for (std::size_t i = 0; i < n; ++i) {
    CardMaterial m;
    m.name = "material-" + std::to_string(i);
    m.reflectance = Rgb(0.1 + 0.02 * double(i % 40), 0.3, 0.5);
    m.srgb = srgb8_from_linear(m.reflectance);
    m.hex = format_hex_colour(m.reflectance);
    m.lit_display = Rgb(0.2, 0.4, 0.6);
    m.lit_srgb = srgb8_from_linear(srgb_decode(m.lit_display));
    m.lit_hex = format_hex_colour(srgb_decode(m.lit_display));
    d.materials.push_back(m);
  }
  return d;
}

std::string read_all(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Page objects of an uncompressed-structure PDF (cairo writes its objects in the clear):
// "/Type /Page" not followed by "s" (the page tree is "/Type /Pages").
int pdf_page_count(const std::string& pdf) {
  const std::regex page("/Type\\s*/Page(?![s])");
  return static_cast<int>(
      std::distance(std::sregex_iterator(pdf.begin(), pdf.end(), page), std::sregex_iterator()));
}

struct Png {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  Srgb8 at(double x_pt, double y_pt, double dpi) const {
    const int x = static_cast<int>(x_pt * dpi / 72), y = static_cast<int>(y_pt * dpi / 72);
    const std::uint8_t* p = &rgb[3 * (std::size_t(y) * width + x)];
    return {p[0], p[1], p[2]};
  }
};

Png load_png(const std::string& path) {
  Png png;
  int channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &png.width, &png.height, &channels, 3);
  EXPECT_NE(data, nullptr) << path << ": " << stbi_failure_reason();
  if (data) {
    png.rgb.assign(data, data + 3 * std::size_t(png.width) * png.height);
    stbi_image_free(data);
  }
  return png;
}

std::string str(const Srgb8& c) {
  return std::to_string(c.r) + "," + std::to_string(c.g) + "," + std::to_string(c.b);
}

// --- data ---

TEST(ColourCardData, EighteenPercentGreyHasItsKnownNumbers) {
  const CardMaterial* grey = find(card_of(hand_made()), "grey");
  ASSERT_NE(grey, nullptr);
  EXPECT_EQ(grey->hex, "#767676");  // sRGB 118: the encoding of 18 % linear
  EXPECT_EQ(grey->srgb, (Srgb8{118, 118, 118}));
  EXPECT_NEAR(grey->lab.l, 116 * std::cbrt(0.18) - 16, 1e-9);
  EXPECT_NEAR(grey->lab.a, 0, 1e-9);
  EXPECT_NEAR(grey->lab.b, 0, 1e-9);
  EXPECT_NEAR(grey->lrv, 18, 1e-9);
}

TEST(ColourCardData, WhiteIsLab100AndLrv100) {
  const CardMaterial* white = find(card_of(hand_made()), "white");
  ASSERT_NE(white, nullptr);
  EXPECT_EQ(white->hex, "#ffffff");
  EXPECT_NEAR(white->lab.l, 100, 1e-9);
  EXPECT_NEAR(white->lrv, 100, 1e-9);
}

TEST(ColourCardData, LitNumbersAreAreaWeightedMeans) {
  const CardMaterial* grey = find(card_of(hand_made()), "grey");
  ASSERT_NE(grey, nullptr);
  EXPECT_NEAR(grey->area_m2, 4, 1e-12);
  EXPECT_EQ(grey->patch_count, 2u);
  EXPECT_NEAR(grey->luminance_cdm2, (1 * 10 + 3 * 30) / 4.0, 1e-9);  // 25, not the plain mean 20
  EXPECT_NEAR(grey->illuminance_lx, (1 * 100 + 3 * 300) / 4.0, 1e-9);
}

TEST(ColourCardData, LitSwatchIsTheMeanLightAtTheGivenExposure) {
  // k·L = 3 for the mean radiance 25 cd/m²: Reinhard 3/4, sRGB-encoded 0.8808 → 225.
  const ColourCardData d = card_of(hand_made(), nullptr, ev_of_exposure_scale(3.0 / 25.0));
  const CardMaterial* grey = find(d, "grey");
  ASSERT_NE(grey, nullptr);
  EXPECT_EQ(grey->lit_srgb, (Srgb8{225, 225, 225})) << str(grey->lit_srgb);
  EXPECT_EQ(grey->lit_hex, "#e1e1e1");
}

TEST(ColourCardData, MaterialAbsentFromTheRoomIsNotListed) {
  const Hand h = hand_made();
  const std::vector<PatchId> room{PatchId(0), PatchId(1), PatchId(1)};  // grey only, 1 repeated
  const ColourCardData d = card_of(h, &room);
  ASSERT_EQ(d.materials.size(), 1u);
  EXPECT_EQ(d.materials[0].name, "grey");
  EXPECT_TRUE(d.glazing.empty());
  EXPECT_NEAR(d.room_area_m2, 4, 1e-12);
  EXPECT_EQ(d.room, "2 patches");
  EXPECT_EQ(find(card_of(h), "absent"), nullptr);  // no patches anywhere
}

TEST(ColourCardData, GlazingIsListedApartWithItsTransmittance) {
  const ColourCardData d = card_of(hand_made());
  EXPECT_EQ(find(d, "glass"), nullptr);
  ASSERT_EQ(d.glazing.size(), 1u);
  EXPECT_EQ(d.glazing[0].name, "glass");
  EXPECT_NEAR(d.glazing[0].transmittance, 0.7, 1e-12);
  EXPECT_NEAR(d.glazing[0].area_m2, 0.5, 1e-12);
}

TEST(ColourCardData, TitleIsTheScenesFolderAndFile) {
  EXPECT_EQ(card_of(hand_made()).title, "studio/scene.json");
}

TEST(ColourCardData, PatchOutsideTheModelIsAnInputError) {
  const std::vector<PatchId> room{PatchId(0), PatchId(9)};
  try {
    card_of(hand_made(), &room);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("patch 9 is not in the model"), std::string::npos)
        << e.what();
  }
}

TEST(ColourCardData, PatchListParsesIdsAndRanges) {
  const std::vector<PatchId> ids = parse_patch_list("4,0-2", "--card-room");
  ASSERT_EQ(ids.size(), 4u);
  EXPECT_EQ(ids[0].value, 4u);
  EXPECT_EQ(ids[3].value, 2u);
  EXPECT_THROW(parse_patch_list("3-1", "--card-room"), InputError);
  EXPECT_THROW(parse_patch_list("1,,2", "--card-room"), InputError);
  EXPECT_THROW(parse_patch_list("a", "--card-room"), InputError);
  EXPECT_THROW(parse_patch_list("", "--card-room"), InputError);
}

// --- layout ---

TEST(ColourCardLayout, FewMaterialsFitOnePage) {
  const Image view{400, 300, std::vector<std::uint8_t>(400 * 300 * 4, 128)};
  const CardLayout l = layout_colour_card(many_materials(3), &view, PageOrientation::Portrait);
  EXPECT_EQ(l.pages, 1);
  ASSERT_TRUE(l.view.has_value());
  EXPECT_NEAR(l.view->w / l.view->h, 400.0 / 300.0, 1e-9);
}

TEST(ColourCardLayout, ManyMaterialsPaginateWithoutOverlapOrOverflow) {
  for (const PageOrientation o : {PageOrientation::Portrait, PageOrientation::Landscape}) {
    const CardLayout l = layout_colour_card(many_materials(40), nullptr, o);
    EXPECT_GE(l.pages, 2);
    ASSERT_EQ(l.rows.size(), 40u);
    for (std::size_t i = 0; i < l.rows.size(); ++i) {
      const CardRowPlace& r = l.rows[i];
      EXPECT_EQ(r.material, i);
      EXPECT_LT(r.page, l.pages);
      EXPECT_GE(r.row.x, 0);
      EXPECT_LE(r.row.x + r.row.w, l.page_w);
      EXPECT_LE(r.row.y + r.row.h, l.page_h - 40);  // above the bottom margin
      for (std::size_t j = 0; j < i; ++j) {
        const CardRowPlace& q = l.rows[j];
        const bool apart = q.page != r.page || q.row.x + q.row.w <= r.row.x ||
                           r.row.x + r.row.w <= q.row.x || q.row.y + q.row.h <= r.row.y ||
                           r.row.y + r.row.h <= q.row.y;
        EXPECT_TRUE(apart) << "rows " << j << " and " << i;
      }
    }
  }
}

// --- output ---

TEST(ColourCardOutput, PdfStartsWithPdfAndHasOnePageForFewMaterials) {
  const std::filesystem::path pdf = out_dir() / "three.pdf";
  std::filesystem::remove(pdf);
  const CardOutput out = write_colour_card(many_materials(3), nullptr, pdf.string(), "");
  const std::string bytes = read_all(pdf);
  EXPECT_EQ(bytes.substr(0, 5), "%PDF-");
  EXPECT_EQ(out.pages, 1);
  EXPECT_EQ(pdf_page_count(bytes), 1);
  EXPECT_TRUE(test::leftover_temps(pdf).empty());
}

TEST(ColourCardOutput, PdfHasThePagesOfTheLayoutForManyMaterials) {
  const std::filesystem::path pdf = out_dir() / "forty.pdf";
  const ColourCardData d = many_materials(40);
  const CardOutput out = write_colour_card(d, nullptr, pdf.string(), "");
  const int pages = layout_colour_card(d, nullptr, PageOrientation::Portrait).pages;
  EXPECT_GE(pages, 2);
  EXPECT_EQ(out.pages, pages);
  EXPECT_EQ(pdf_page_count(read_all(pdf)), pages);
}

TEST(ColourCardOutput, PngIsA4At150DpiWithTheSwatchColours) {
  const Hand h = hand_made();
  const ColourCardData d = card_of(h, nullptr, ev_of_exposure_scale(3.0 / 25.0));
  const Image view{64, 48, std::vector<std::uint8_t>(64 * 48 * 4, 200)};
  const std::filesystem::path png = out_dir() / "hand.png";
  std::filesystem::remove(png);
  const CardOutput out = write_colour_card(d, &view, "", png.string());
  ASSERT_EQ(out.png_files.size(), 1u);
  const Png img = load_png(png.string());
  EXPECT_EQ(img.width, 1240);  // 210 mm at 150 dpi
  EXPECT_EQ(img.height, 1754);
  const CardLayout l = layout_colour_card(d, &view, PageOrientation::Portrait);
  for (const CardRowPlace& r : l.rows) {
    const CardMaterial& m = d.materials[r.material];
    EXPECT_EQ(img.at(r.pure.x + r.pure.w / 2, r.pure.y + r.pure.h / 2, 150), m.srgb) << m.name;
    EXPECT_EQ(img.at(r.lit.x + r.lit.w / 2, r.lit.y + r.lit.h / 2, 150), m.lit_srgb) << m.name;
  }
  EXPECT_EQ(img.at(l.view->x + l.view->w / 2, l.view->y + l.view->h / 2, 150),
            (Srgb8{200, 200, 200}));
  const Srgb8 white{255, 255, 255};  // the view stays in its box: paper around it
  EXPECT_EQ(img.at(l.view->x + l.view->w / 2, l.view->y + l.view->h + 3, 150), white);
  EXPECT_EQ(img.at(l.view->x + l.view->w + 3, l.view->y + l.view->h / 2, 150), white);
  EXPECT_EQ(img.at(5, 5, 150), white);
}

TEST(ColourCardOutput, PngPagesFollowThePdfPages) {
  const std::filesystem::path png = out_dir() / "forty.png";
  const CardOutput out = write_colour_card(many_materials(40), nullptr, "", png.string(),
                                           CardOutputOptions{PageOrientation::Landscape, 40, {}});
  ASSERT_GE(out.pages, 2);
  ASSERT_EQ(out.png_files.size(), std::size_t(out.pages));
  EXPECT_EQ(out.png_files[1], (out_dir() / "forty-2.png").string());
  const Png second = load_png(out.png_files[1]);
  EXPECT_EQ(second.width, static_cast<int>(std::lround(kA4LongPt * 40 / 72)));  // landscape
}

TEST(ColourCardOutput, IccProfileConvertsTheSwatches) {
  // A linear-sRGB "device": its values are the linear reflectance, 18 % grey → 46, not 118.
  const std::filesystem::path icc = out_dir() / "linear-srgb.icc";
  const std::vector<std::uint8_t> bytes = IccProfile::linear_srgb().bytes();
  std::ofstream(icc, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  const ColourCardData d = card_of(hand_made());
  const std::filesystem::path png = out_dir() / "icc.png";
  CardOutputOptions options;
  options.icc_profile = icc.string();
  const CardOutput out = write_colour_card(d, nullptr, "", png.string(), options);
  EXPECT_NE(out.colour_space.find("linear-srgb.icc"), std::string::npos) << out.colour_space;
  const CardLayout l = layout_colour_card(d, nullptr, PageOrientation::Portrait);
  const CardRowPlace& grey = l.rows[0];
  ASSERT_EQ(d.materials[grey.material].name, "grey");
  const Srgb8 got =
      load_png(png.string()).at(grey.pure.x + grey.pure.w / 2, grey.pure.y + grey.pure.h / 2, 150);
  EXPECT_NEAR(got.r, 46, 1) << str(got);
}

TEST(ColourCardOutput, UnwritablePathIsAnInputErrorNamingIt) {
  const std::string pdf = "/nonexistent-dir/card.pdf";
  try {
    write_colour_card(many_materials(2), nullptr, pdf, "");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(pdf), std::string::npos) << e.what();
  }
}

TEST(ColourCardOutput, MissingIccProfileIsAnInputErrorNamingIt) {
  CardOutputOptions options;
  options.icc_profile = "/nonexistent/printer.icc";
  const std::filesystem::path pdf = out_dir() / "never.pdf";
  EXPECT_THROW(write_colour_card(many_materials(2), nullptr, pdf.string(), "", options),
               InputError);
  EXPECT_FALSE(std::filesystem::exists(pdf));
}

TEST(ColourCardRequest, FlagsFillTheRequest) {
  CLI::App app;
  ColourCardRequest card;
  card.add_flags(app);
  app.parse(
      "--card-pdf a.pdf --card-png a.png --card-room 0-3 --card-landscape --card-dpi 200 "
      "--card-icc p.icc --card-title T --card-cpu",
      false);
  EXPECT_EQ(card.pdf, "a.pdf");
  EXPECT_EQ(card.png, "a.png");
  EXPECT_EQ(card.room, "0-3");
  EXPECT_EQ(card.output.orientation, PageOrientation::Landscape);
  EXPECT_EQ(card.output.png_dpi, 200);
  EXPECT_EQ(card.output.icc_profile, "p.icc");
  EXPECT_EQ(card.title, "T");
  EXPECT_TRUE(card.cpu);
}

// --- the headless job on the window room ---

ScreenshotRequest small_shot() {
  ScreenshotRequest shot;
  shot.file = test::window_room_model().string();
  shot.width = 160;
  shot.height = 120;
  shot.eval.materials = {"jamb=#ff8800"};
  shot.eval.date = "2026-06-21";
  shot.eval.time = "15:00";
  return shot;
}

const CardMaterial* find_in(const ColourCardResult& r, const std::string& name) {
  return find(r.data, name);
}

TEST(ColourCardJob, WindowRoomCardOnTheGpuWritesPdfPngAndScreenshot) {
  test::gl_context();
  ScreenshotRequest shot = small_shot();
  shot.png = (out_dir() / "window-room-view.png").string();
  ColourCardRequest card;
  card.pdf = (out_dir() / "window-room.pdf").string();
  card.png = (out_dir() / "window-room.png").string();
  card.output.png_dpi = 72;
  std::filesystem::remove(card.pdf);
  const ColourCardResult r = render_colour_card(shot, card, nullptr);
  EXPECT_EQ(r.output.pages, 1);
  const std::string pdf = read_all(card.pdf);
  EXPECT_EQ(pdf.substr(0, 5), "%PDF-");
  EXPECT_EQ(pdf_page_count(pdf), 1);
  EXPECT_EQ(load_png(card.png).width, static_cast<int>(std::lround(kA4ShortPt)));
  EXPECT_EQ(load_png(shot.png).width, shot.width);
  const CardMaterial* jamb = find_in(r, "jamb");
  ASSERT_NE(jamb, nullptr);
  EXPECT_EQ(jamb->hex, "#ff8800");  // the --material edit reaches the card
  EXPECT_GT(jamb->lit_srgb.r, jamb->lit_srgb.b);
  EXPECT_EQ(r.data.glazing.size(), 1u);
}

// At a fixed exposure (auto exposure is the renderer's choice over what it draws, which may
// include more than the evaluation, e.g. the view through glazing).
TEST(ColourCardJob, CpuAndGpuCardsAgreeAtAFixedExposure) {
  test::gl_context();
  ScreenshotRequest shot = small_shot();
  shot.render.exposure = ExposureSetting::parse("11.5");
  shot.render.display = DisplayMode::Photographic;
  ColourCardRequest card;
  card.png = (out_dir() / "window-room-gpu.png").string();
  card.output.png_dpi = 40;
  const ColourCardResult gpu = render_colour_card(shot, card, nullptr);
  card.png = (out_dir() / "window-room-cpu.png").string();
  card.cpu = true;
  const ColourCardResult cpu = render_colour_card(shot, card, nullptr);
  EXPECT_EQ(gpu.data.ev, 11.5);
  EXPECT_EQ(cpu.data.ev, 11.5);
  ASSERT_EQ(cpu.data.materials.size(), gpu.data.materials.size());
  ASSERT_GE(cpu.data.materials.size(), 4u);
  for (std::size_t i = 0; i < cpu.data.materials.size(); ++i) {
    const CardMaterial &c = cpu.data.materials[i], &g = gpu.data.materials[i];
    EXPECT_NEAR(c.luminance_cdm2, g.luminance_cdm2, 1e-6 * g.luminance_cdm2) << c.name;
    EXPECT_NEAR(c.lit_srgb.r, g.lit_srgb.r, 1) << c.name;
    EXPECT_NEAR(c.lit_srgb.g, g.lit_srgb.g, 1) << c.name;
    EXPECT_NEAR(c.lit_srgb.b, g.lit_srgb.b, 1) << c.name;
  }
}

TEST(ColourCardJob, RoomOfTheJambPatchesListsOnlyTheJamb) {
  const ModelFile file(test::window_room_model());
  std::string room;
  for (std::uint32_t p = 0; p < file.tables().patch_count(); ++p)
    if (file.tables().materials[file.tables().patch_material[p]].name == "jamb")
      room += (room.empty() ? "" : ",") + std::to_string(p);
  ColourCardRequest card;
  card.pdf = (out_dir() / "window-room-jamb.pdf").string();
  card.room = room;
  card.cpu = true;
  const ColourCardResult r = render_colour_card(small_shot(), card, nullptr);
  ASSERT_EQ(r.data.materials.size(), 1u);
  EXPECT_EQ(r.data.materials[0].name, "jamb");
  EXPECT_TRUE(r.data.glazing.empty());
}

TEST(ColourCardJob, CpuAndScreenshotExcludeEachOther) {
  ScreenshotRequest shot = small_shot();
  shot.png = (out_dir() / "unused.png").string();
  ColourCardRequest card;
  card.pdf = (out_dir() / "unused.pdf").string();
  card.cpu = true;
  EXPECT_THROW(render_colour_card(shot, card, nullptr), InputError);
}

}  // namespace
}  // namespace ca
