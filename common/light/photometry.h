// Photometric luminaires (docs/scene-format.md, "Lights"): the intensity distribution of a
// luminaire from its IES LM-63 (.ies) or EULUMDAT (.ldt) file, and its orientation in the
// scene. Type C photometry only (the one of interior luminaires): C is the azimuth about the
// luminaire's axis from its C0 plane, γ the angle from its nadir.
//
// Between the file's angles the intensity is bilinear in (C, γ) (LM-63 and EULUMDAT leave
// interpolation to the program; bilinear is what lighting programs do and keeps the table's
// values at its angles); outside the measured γ range it is 0. The files' symmetries
// (rotational, one or two mirror planes) are unfolded when looking up a C.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/types.h"

namespace ca {

// An intensity table in candela over C planes and γ angles (degrees), as a file gives it.
class Photometry {
 public:
  enum class Symmetry {
    Rotational,    // one C plane for all
    Quadrants,     // C 0..90 given, mirrored about C0–C180 and C90–C270
    AboutC0C180,   // C 0..180 given
    AboutC90C270,  // C 90..270 given
    None,          // C 0..<360 given, wrapping to 360
  };

  // `intensity_cd[c * gammas.size() + g]` for the c-th plane and g-th angle. Throws
  // InputError (naming `source`) when angles are not increasing, out of range, or do not
  // match `symmetry`, or an intensity is negative or not finite.
  Photometry(std::vector<double> c_planes_deg, std::vector<double> gammas_deg,
             std::vector<double> intensity_cd, Symmetry symmetry, const std::string& source);

  // Reads a .ies or .ldt file (by extension). InputError with file, line and what is wrong.
  static Photometry read(const std::filesystem::path& file);
  static Photometry parse_ies(std::string_view text, const std::string& source);
  static Photometry parse_eulumdat(std::string_view text, const std::string& source);

  // Interpolated intensity (cd) at azimuth `c_deg` (any value, taken modulo 360) and
  // `gamma_deg` in [0, 180].
  double intensity_cd(double c_deg, double gamma_deg) const;
  // ∫ I dω over the sphere (lm), of the interpolated table.
  double luminaire_flux_lm() const { return flux_lm_; }
  double max_intensity_cd() const { return max_cd_; }
  // The luminaire's output as the file itself states it (lm), 0 when it states none: IES
  // lamps × lumens per lamp × ballast factor for relative photometry (for a luminaire that
  // loses nothing; absolute photometry, lumens −1, states none); EULUMDAT the light output
  // ratio times the first lamp set's flux.
  double stated_flux_lm() const { return stated_flux_lm_; }
  const std::string& source() const { return source_; }

 private:
  double plane(double c_deg, std::size_t* lo, std::size_t* hi) const;
  double along(std::size_t plane, double gamma_deg) const;

  std::vector<double> c_, gamma_, cd_;
  Symmetry symmetry_;
  std::string source_;
  double flux_lm_ = 0, max_cd_ = 0, stated_flux_lm_ = 0;
};

// A luminaire placed in the scene: its table, the world direction of its nadir (γ = 0) and of
// its C0 plane. `relative(d)` is 4π I(d) / Φ: 1 everywhere for an isotropic source, so that a
// point light of flux Φ has intensity Φ / 4π · relative(d) in direction d.
class LuminaireDistribution {
 public:
  // `nadir` unit; `c0` not parallel to it (made orthogonal here). CA_CHECKs both.
  LuminaireDistribution(Photometry table, const Vec3& nadir, const Vec3& c0);

  const Photometry& table() const { return table_; }
  const Vec3& nadir() const { return nadir_; }
  const Vec3& c0() const { return c0_; }
  // d: unit world direction from the luminaire.
  double relative(const Vec3& d) const;
  double max_relative() const;

 private:
  Photometry table_;
  Vec3 nadir_, c0_, c90_;
};

}  // namespace ca
