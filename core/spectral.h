// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// In-band radiometry (docs/stars.md, "Radiometry"): the solar spectrum, a camera's spectral band
// (quantum efficiency × filter transmission, or a flat band by its edges), and star spectra from
// V magnitude and B−V colour.
//
// With a band the renderer works in in-band radiance: the solar irradiance it uses is
// ∫ E☉(λ) F(λ) dλ (F the filter, 1 inside a flat band), and electrons follow from the photons
// ∫ E☉(λ) F(λ) QE(λ) λ/(h c) dλ that this energy carries. A star's spectrum differs from the
// Sun's, so a star is deposited as the solar in-band irradiance that yields its own electrons.
// Without a band (the paper's examples), all of 1361 W/m² counts, at one wavelength.

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace celestim {

// ASTM E-490-00a (2000), the zero-air-mass solar spectral irradiance at 1 au, as the Debian
// package python3-pyspectral installs it (µm, W m⁻² µm⁻¹; integrates to 1366.1 W/m²).
inline constexpr const char* kDefaultSolarSpectrumFile =
    "/usr/lib/python3/dist-packages/pyspectral/data/e490_00a.dat";
// V = 0: F_λ = 3.631e-11 W m⁻² nm⁻¹ at the V band's effective wavelength, 548 nm (Bessell,
// Castelli & Plez 1998, A&A 333, 231, Table A2). A star's spectrum is a black body at the
// temperature of its B−V, scaled to this flux density at 548 nm.
inline constexpr double kVZeroPointFlux_W_m2_nm = 3.631e-11;
inline constexpr double kVReferenceWavelength_nm = 548.0;
// The Sun's apparent V magnitude at 1 au (Bessell, Castelli & Plez 1998): the grey model's star
// brightness is 1361 W/m² × 10^(−0.4 (V − V☉)).
inline constexpr double kSunVMagnitude = -26.74;

// A tabulated function of wavelength, linear between points, 0 outside them.
struct SpectralTable {
  std::vector<double> wavelength_nm;  // strictly increasing
  std::vector<double> value;
  double At(double nm) const;
  double MinNm() const { return wavelength_nm.front(); }
  double MaxNm() const { return wavelength_nm.back(); }
};

// Reads a two-column text table (wavelength in µm, spectral irradiance in W m⁻² µm⁻¹; '#' lines
// are comments), as ASTM E-490 is distributed, into nm and W m⁻² nm⁻¹. Throws MissingFileError
// for a missing file and InputError naming the line of a bad one.
SpectralTable ReadSolarSpectrum(const std::string& file);

// The camera's spectral band (a Scene sensor's "band" block, docs/config.md).
struct BandDesc {
  double min_nm = 0, max_nm = 0;  // the band's edges; the tables' common span when not given
  std::optional<SpectralTable> quantum_efficiency;  // none: the sensor's scalar QE, flat
  std::optional<SpectralTable> filter;              // none: 1 (a flat band)
  std::string solar_spectrum_file = kDefaultSolarSpectrumFile;
};

// What the renderer and sensor need of a band, computed once when the scene is read.
struct BandRadiometry {
  double solar_irradiance_W_m2 = 0;    // ∫ E☉ F dλ at 1 au
  double electrons_per_joule = 0;      // electrons per joule of that in-band energy (QE included)
  double solar_v_magnitude = 0;        // the Sun's V through the model (a check of the spectrum)
  double effective_wavelength_nm = 0;  // mean wavelength of the detected solar photons
  // Solar in-band irradiance that gives the electrons of a V = 0 star, per B−V step of
  // kColourStep from kColourMin (interpolated linearly).
  std::vector<double> star_v0_irradiance_W_m2;
  static constexpr double kColourMin = -0.5, kColourMax = 3.5, kColourStep = 0.01;
  double StarIrradiance_W_m2(double v_mag, double b_v) const;
};

// ∫ E☉ F dλ, the photon-weighted integral, and the star table for `band`, with `scalar_qe` the
// QE of a band without a QE table. Throws InputError when the band and the spectrum do not
// overlap.
BandRadiometry ComputeBandRadiometry(const BandDesc& band,
                                     const SpectralTable& sun,
                                     double scalar_qe);

// Black-body spectral radiance at `wavelength_nm`, W m⁻² sr⁻¹ nm⁻¹.
double PlanckSpectralRadiance(double wavelength_nm, double temperature_K);
// Effective temperature of a star of colour B−V (Ballesteros 2012, EPL 97, 34008, eq. 14).
double TemperatureFromColour(double b_v);
// A star's spectral flux density at the aperture, W m⁻² nm⁻¹ (the model above).
double StarSpectralFlux_W_m2_nm(double wavelength_nm, double v_mag, double b_v);
// The grey model (no band): solar-equivalent irradiance of a star, W/m².
double GreyStarIrradiance_W_m2(double v_mag);

}  // namespace celestim
