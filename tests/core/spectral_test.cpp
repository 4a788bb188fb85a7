// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// In-band radiometry against hand computations: the solar in-band irradiance of a flat band is
// the trapezoid integral of the ASTM E-490 table read here independently; a V = 0 star of Vega's
// colour gives the photons of a black body scaled to the V zero point (integrated here with
// Simpson's rule); magnitudes scale flux by 10^(−0.4 Δm); a flat spectrum reduces the band
// model to the one-wavelength model at the band's mean wavelength.

#include "core/spectral.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/config_io.h"
#include "core/errors.h"

namespace celestim {
namespace {

constexpr double kH = 6.62607015e-34, kC = 299792458.0, kK = 1.380649e-23;

// The E-490 table as (nm, W m⁻² nm⁻¹), parsed without celestim.
std::vector<std::pair<double, double>> E490() {
  std::ifstream in(kDefaultSolarSpectrumFile);
  EXPECT_TRUE(in) << kDefaultSolarSpectrumFile << " (Debian package python3-pyspectral)";
  std::vector<std::pair<double, double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    double um = 0, value = 0;
    if (fields >> um >> value) rows.emplace_back(um * 1000.0, value / 1000.0);
  }
  return rows;
}

double TableAt(const std::vector<std::pair<double, double>>& rows, double nm) {
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].first >= nm) {
      const double t = (nm - rows[i - 1].first) / (rows[i].first - rows[i - 1].first);
      return rows[i - 1].second + t * (rows[i].second - rows[i - 1].second);
    }
  }
  return 0;
}

BandRadiometry FlatBand(double min_nm, double max_nm, double qe) {
  BandDesc band;
  band.min_nm = min_nm;
  band.max_nm = max_nm;
  return ComputeBandRadiometry(band, ReadSolarSpectrum(kDefaultSolarSpectrumFile), qe);
}

TEST(Spectral, SolarInBandIrradianceOfAFlatBandIsTheTableIntegral) {
  const auto rows = E490();
  ASSERT_GT(rows.size(), 100u);
  // Trapezoid over the table's own points, with the band edges interpolated.
  double expected = 0;
  double previous_nm = 400, previous = TableAt(rows, 400);
  for (const auto& [nm, value] : rows) {
    if (nm <= 400) continue;
    const double x = std::min(nm, 700.0), y = nm < 700 ? value : TableAt(rows, 700);
    expected += 0.5 * (previous + y) * (x - previous_nm);
    previous_nm = x;
    previous = y;
    if (nm >= 700) break;
  }
  const BandRadiometry band = FlatBand(400, 700, 1.0);
  EXPECT_NEAR(band.solar_irradiance_W_m2, expected, 1e-3 * expected);
  // About 38 % of the 1361 W/m² of the grey model falls in 400-700 nm.
  EXPECT_NEAR(band.solar_irradiance_W_m2 / 1361.0, 0.38, 0.02);
  // The Sun's V magnitude through the table, against −26.74 (Bessell, Castelli & Plez 1998).
  EXPECT_NEAR(band.solar_v_magnitude, kSunVMagnitude, 0.06);
}

double Planck(double nm, double temperature) {
  const double m = nm * 1e-9;
  return 2 * kH * kC * kC / std::pow(m, 5) / (std::exp(kH * kC / (m * kK * temperature)) - 1);
}

TEST(Spectral, ElectronsOfAVegaColouredZeroMagnitudeStarMatchAHandComputation) {
  // Flat 500-600 nm band, QE 0.8; star V = 0, B−V = 0 (Vega's colour).
  const double qe = 0.8;
  const double temperature = 4600.0 * (1.0 / 1.7 + 1.0 / 0.62);  // Ballesteros 2012: 10 125 K
  EXPECT_NEAR(TemperatureFromColour(0.0), temperature, 1e-9);
  // Photons s⁻¹ m⁻²: ∫ 3.631e-11 B(λ,T)/B(548 nm,T) · QE λ/(h c) dλ, Simpson with 1000 steps.
  const int steps = 1000;
  double photons = 0;
  for (int i = 0; i <= steps; ++i) {
    const double nm = 500.0 + 100.0 * i / steps;
    const double weight = (i == 0 || i == steps) ? 1 : (i % 2 ? 4 : 2);
    const double flux = 3.631e-11 * Planck(nm, temperature) / Planck(548.0, temperature);
    photons += weight * flux * qe * nm * 1e-9 / (kH * kC);
  }
  photons *= (100.0 / steps) / 3.0;
  const BandRadiometry band = FlatBand(500, 600, qe);
  const double electrons = band.StarIrradiance_W_m2(0.0, 0.0) * band.electrons_per_joule;
  EXPECT_NEAR(electrons, photons, 0.01 * photons);
  // The rule of thumb: a V = 0 star gives about 1000 photons s⁻¹ cm⁻² Å⁻¹ near 550 nm.
  EXPECT_NEAR(photons / qe / (1e4 * 1000.0 * 1000.0), 1.0, 0.1);  // cm²/m², Å over 100 nm
}

TEST(Spectral, MagnitudesScaleTheFluxByTenToTheMinusFourTenths) {
  const BandRadiometry band = FlatBand(400, 900, 0.6);
  for (const double b_v : {-0.3, 0.0, 0.65, 1.5, 3.0}) {
    const double zero = band.StarIrradiance_W_m2(0.0, b_v);
    for (int m = 1; m <= 10; ++m) {
      EXPECT_NEAR(band.StarIrradiance_W_m2(m, b_v) / zero,
                  std::pow(10.0, -0.4 * m),
                  0.01 * std::pow(10.0, -0.4 * m));
    }
    EXPECT_TRUE(std::isfinite(zero) && zero > 0);
  }
  // A red star gives more in a red band than a blue one of the same V.
  const BandRadiometry red = FlatBand(700, 900, 1.0);
  EXPECT_GT(red.StarIrradiance_W_m2(5, 1.5), 2.0 * red.StarIrradiance_W_m2(5, -0.2));
  // The grey model: V☉ gives 1361 W/m².
  EXPECT_NEAR(GreyStarIrradiance_W_m2(kSunVMagnitude), 1361.0, 1e-9);
}

TEST(Spectral, AFlatSpectrumReducesToTheOneWavelengthModelAtTheBandMean) {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / "celestim_flat_spectrum.dat";
  {
    std::ofstream out(file);
    out << "# flat\n0.2 1000\n1.2 1000\n";
  }
  BandDesc band;
  band.min_nm = 400;
  band.max_nm = 700;
  const BandRadiometry flat = ComputeBandRadiometry(band, ReadSolarSpectrum(file.string()), 0.5);
  EXPECT_NEAR(flat.solar_irradiance_W_m2, 300.0, 1e-9);
  SensorDesc grey;
  grey.quantum_efficiency = 0.5;
  grey.wavelength_nm = 550.0;
  EXPECT_NEAR(flat.electrons_per_joule, grey.ElectronsPerJoule(), 1e-9 * grey.ElectronsPerJoule());
  std::filesystem::remove(file);
}

nlohmann::json SceneWithSensor(const nlohmann::json& sensor_extra) {
  nlohmann::json sensor = {{"aperture_diameter_m", 0.02}, {"exposure_s", 0.1}};
  sensor.update(sensor_extra);
  return {{"camera", {{"resolution_px", {64, 64}}, {"fov_deg", 10}}}, {"sensor", sensor}};
}

TEST(Spectral, SceneBandsSetTheSolarConstantAndRefuseContradictions) {
  const SceneDesc flat = ReadScene(
      SceneWithSensor({{"band", {{"edges_nm", {400, 700}}}}, {"quantum_efficiency", 0.7}}),
      "s.json");
  ASSERT_TRUE(flat.sensor->band_radiometry);
  EXPECT_NEAR(flat.SolarConstant_W_m2(), FlatBand(400, 700, 1).solar_irradiance_W_m2, 1e-9);
  EXPECT_NEAR(flat.NominalIrradiance(), flat.SolarConstant_W_m2(), 1e-12);
  // Round trip through the Scene JSON.
  const SceneDesc again = ReadScene(SceneToJson(flat), "s.json");
  EXPECT_NEAR(again.sensor->ElectronsPerJoule(), flat.sensor->ElectronsPerJoule(), 1e-6);

  // A QE table and a filter: the band spans their overlap.
  const SceneDesc tables = ReadScene(
      SceneWithSensor(
          {{"band",
            {{"quantum_efficiency",
              {{"wavelength_nm", {350, 550, 1000}}, {"value", {0.2, 0.7, 0.1}}}},
             {"filter",
              {{"wavelength_nm", {450, 460, 640, 650}}, {"transmission", {0, 0.9, 0.9, 0}}}}}}}),
      "s.json");
  EXPECT_DOUBLE_EQ(tables.sensor->band->min_nm, 450);
  EXPECT_DOUBLE_EQ(tables.sensor->band->max_nm, 650);
  EXPECT_LT(tables.SolarConstant_W_m2(), flat.SolarConstant_W_m2());

  EXPECT_THROW(
      ReadScene(SceneWithSensor({{"band", {{"edges_nm", {400, 700}}}}, {"wavelength_nm", 550}}),
                "s.json"),
      ConfigError);
  EXPECT_THROW(ReadScene(SceneWithSensor({{"band", {{"edges_nm", {700, 400}}}}}), "s.json"),
               ConfigError);
  EXPECT_THROW(
      ReadScene(
          SceneWithSensor(
              {{"band", {{"filter", {{"wavelength_nm", {400, 500}}, {"transmission", {0.5}}}}}}}),
          "s.json"),
      ConfigError);
  EXPECT_THROW(
      ReadScene(
          SceneWithSensor(
              {{"band", {{"edges_nm", {400, 700}}, {"solar_spectrum", "no_such_spectrum.dat"}}}}),
          "s.json"),
      ConfigError);
  EXPECT_THROW(ReadSolarSpectrum("/nonexistent/e490.dat"), MissingFileError);
}

}  // namespace
}  // namespace celestim
