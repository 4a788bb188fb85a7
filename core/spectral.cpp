// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/spectral.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/errors.h"

namespace celestim {
namespace {

constexpr double kPlanck_J_s = 6.62607015e-34;
constexpr double kSpeedOfLight_m_s = 299792458.0;
constexpr double kBoltzmann_J_K = 1.380649e-23;
constexpr double kGreySolarConstant_W_m2 = 1361.0;

// The integration grid over [a, b]: steps of at most 0.5 nm plus every table point inside, so
// that a trapezoid over it integrates each piecewise-linear table exactly where it is alone.
std::vector<double> IntegrationGrid(double a,
                                    double b,
                                    const std::vector<const SpectralTable*>& tables) {
  std::vector<double> grid;
  const int steps = std::max(1, static_cast<int>(std::ceil((b - a) / 0.5)));
  for (int i = 0; i <= steps; ++i) grid.push_back(a + (b - a) * i / steps);
  for (const SpectralTable* table : tables) {
    for (double nm : table->wavelength_nm)
      if (nm > a && nm < b) grid.push_back(nm);
  }
  std::sort(grid.begin(), grid.end());
  grid.erase(std::unique(grid.begin(), grid.end()), grid.end());
  return grid;
}

template <typename F>
double Trapezoid(const std::vector<double>& grid, F f) {
  double sum = 0, previous = f(grid.front());
  for (std::size_t i = 1; i < grid.size(); ++i) {
    const double current = f(grid[i]);
    sum += 0.5 * (previous + current) * (grid[i] - grid[i - 1]);
    previous = current;
  }
  return sum;
}

double PhotonsPerJoule(double nm) { return nm * 1e-9 / (kPlanck_J_s * kSpeedOfLight_m_s); }

}  // namespace

double SpectralTable::At(double nm) const {
  if (wavelength_nm.empty() || nm < wavelength_nm.front() || nm > wavelength_nm.back()) return 0;
  const auto upper = std::upper_bound(wavelength_nm.begin(), wavelength_nm.end(), nm);
  if (upper == wavelength_nm.end()) return value.back();
  const std::size_t i = static_cast<std::size_t>(upper - wavelength_nm.begin());
  const double t = (nm - wavelength_nm[i - 1]) / (wavelength_nm[i] - wavelength_nm[i - 1]);
  return value[i - 1] + t * (value[i] - value[i - 1]);
}

SpectralTable ReadSolarSpectrum(const std::string& file) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) {
    throw MissingFileError("solar spectrum " + file +
                           " not found (ASTM E-490: Debian package python3-pyspectral)");
  }
  std::ifstream in(file);
  SpectralTable table;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    double micron = 0, irradiance = 0;
    if (!(fields >> micron >> irradiance) || !(micron > 0) || !(irradiance >= 0) ||
        !std::isfinite(irradiance)) {
      throw InputError(file + ":" + std::to_string(line_number) +
                       ": expected a wavelength in µm and an irradiance in W m⁻² µm⁻¹, got '" +
                       line + "'");
    }
    const double nm = micron * 1000.0;
    if (!table.wavelength_nm.empty() && !(nm > table.wavelength_nm.back())) {
      throw InputError(file + ":" + std::to_string(line_number) + ": wavelengths must increase");
    }
    table.wavelength_nm.push_back(nm);
    table.value.push_back(irradiance / 1000.0);  // per µm → per nm
  }
  if (table.wavelength_nm.size() < 2) throw InputError(file + ": fewer than two spectrum lines");
  return table;
}

double PlanckSpectralRadiance(double wavelength_nm, double temperature_K) {
  const double lambda_m = wavelength_nm * 1e-9;
  const double x = kPlanck_J_s * kSpeedOfLight_m_s / (lambda_m * kBoltzmann_J_K * temperature_K);
  const double per_m = 2.0 * kPlanck_J_s * kSpeedOfLight_m_s * kSpeedOfLight_m_s /
                       std::pow(lambda_m, 5) / std::expm1(x);
  return per_m * 1e-9;
}

double TemperatureFromColour(double b_v) {
  return 4600.0 * (1.0 / (0.92 * b_v + 1.7) + 1.0 / (0.92 * b_v + 0.62));
}

double StarSpectralFlux_W_m2_nm(double wavelength_nm, double v_mag, double b_v) {
  const double temperature = TemperatureFromColour(b_v);
  return kVZeroPointFlux_W_m2_nm * std::pow(10.0, -0.4 * v_mag) *
         PlanckSpectralRadiance(wavelength_nm, temperature) /
         PlanckSpectralRadiance(kVReferenceWavelength_nm, temperature);
}

double GreyStarIrradiance_W_m2(double v_mag) {
  return kGreySolarConstant_W_m2 * std::pow(10.0, -0.4 * (v_mag - kSunVMagnitude));
}

double BandRadiometry::StarIrradiance_W_m2(double v_mag, double b_v) const {
  const double position = (std::clamp(b_v, kColourMin, kColourMax) - kColourMin) / kColourStep;
  const std::size_t last = star_v0_irradiance_W_m2.size() - 1;
  const std::size_t i = std::min(static_cast<std::size_t>(position), last - 1);
  const double t = std::min(position - static_cast<double>(i), 1.0);
  const double v0 = star_v0_irradiance_W_m2[i] +
                    t * (star_v0_irradiance_W_m2[i + 1] - star_v0_irradiance_W_m2[i]);
  return v0 * std::pow(10.0, -0.4 * v_mag);
}

BandRadiometry ComputeBandRadiometry(const BandDesc& band,
                                     const SpectralTable& sun,
                                     double scalar_qe) {
  const double a = std::max(band.min_nm, sun.MinNm());
  const double b = std::min(band.max_nm, sun.MaxNm());
  if (!(b > a)) {
    throw InputError("the band [" + std::to_string(band.min_nm) + ", " +
                     std::to_string(band.max_nm) + "] nm lies outside the solar spectrum");
  }
  std::vector<const SpectralTable*> tables = {&sun};
  if (band.quantum_efficiency) tables.push_back(&*band.quantum_efficiency);
  if (band.filter) tables.push_back(&*band.filter);
  const std::vector<double> grid = IntegrationGrid(a, b, tables);
  const auto filter = [&](double nm) { return band.filter ? band.filter->At(nm) : 1.0; };
  const auto qe = [&](double nm) {
    return band.quantum_efficiency ? band.quantum_efficiency->At(nm) : scalar_qe;
  };
  BandRadiometry out;
  out.solar_irradiance_W_m2 = Trapezoid(grid, [&](double nm) { return sun.At(nm) * filter(nm); });
  if (!(out.solar_irradiance_W_m2 > 0)) {
    throw InputError("the band passes no sunlight (filter transmission is 0 over it)");
  }
  const double solar_electrons = Trapezoid(
      grid, [&](double nm) { return sun.At(nm) * filter(nm) * qe(nm) * PhotonsPerJoule(nm); });
  if (!(solar_electrons > 0)) {
    throw InputError("the band detects nothing (quantum efficiency × filter is 0 over it)");
  }
  out.electrons_per_joule = solar_electrons / out.solar_irradiance_W_m2;
  out.effective_wavelength_nm =
      Trapezoid(
          grid,
          [&](double nm) { return sun.At(nm) * filter(nm) * qe(nm) * PhotonsPerJoule(nm) * nm; }) /
      solar_electrons;
  out.solar_v_magnitude =
      -2.5 * std::log10(sun.At(kVReferenceWavelength_nm) / kVZeroPointFlux_W_m2_nm);
  const int steps = static_cast<int>(std::lround(
      (BandRadiometry::kColourMax - BandRadiometry::kColourMin) / BandRadiometry::kColourStep));
  for (int i = 0; i <= steps; ++i) {
    const double b_v = BandRadiometry::kColourMin + i * BandRadiometry::kColourStep;
    const double star_electrons = Trapezoid(grid, [&](double nm) {
      return StarSpectralFlux_W_m2_nm(nm, 0.0, b_v) * filter(nm) * qe(nm) * PhotonsPerJoule(nm);
    });
    out.star_v0_irradiance_W_m2.push_back(star_electrons / out.electrons_per_joule);
  }
  return out;
}

}  // namespace celestim
