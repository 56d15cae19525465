// The CSV tables of ca-eval and ca-reference (one header line, then a row per patch or
// sensor). Written to a temporary name and renamed, so a failed run leaves no partial file.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "common/evaluation/evaluator.h"
#include "common/evaluation/grid_stats.h"
#include "common/evaluation/model.h"

namespace ca {

// One CSV field per RFC 4180: as it is, or in double quotes (inner quotes doubled) when it
// holds a comma, a double quote, a line break or leading/trailing space.
std::string csv_field(std::string_view text);

// patch, material, area, cx, cy, cz, nx, ny, nz, E_r, E_g, E_b, illuminance_lx, B_r, B_g, B_b,
// luminance_cdm2
void write_patch_csv(const std::filesystem::path& path, const Model& model, const Evaluation& e);
// sensor, x, y, z, nx, ny, nz, E_r, E_g, E_b, illuminance_lx
void write_sensor_csv(const std::filesystem::path& path, const Model& model, const Evaluation& e);

// grid, columns, rows, points, E_mean_lx, E_min_lx, E_max_lx, U0, target_lx,
// points_at_target_pct, area_at_target_pct, DF_mean_pct, DF_median_pct (the last two empty
// unless the light is the CIE overcast sky without the sun)
void write_grid_csv(const std::filesystem::path& path, const std::vector<GridStats>& grids);

// What both ca-eval and ca-reference do with a result: the CSV files that were asked for
// (empty path: none) and one "sensor NAME: E lx" line per sensor on `out`.
void write_outputs(const Model& model, const Evaluation& e, const std::filesystem::path& patch_csv,
                   const std::filesystem::path& sensor_csv, std::ostream& out);

}  // namespace ca
