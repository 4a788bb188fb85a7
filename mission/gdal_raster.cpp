// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mission/gdal_raster.h"

#include <gdal_priv.h>

#include <memory>
#include <mutex>

#include "core/errors.h"

namespace celestim {
namespace {

void RegisterDrivers() {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
}

// GDAL reports through a global handler; the quiet handler keeps its messages off the
// terminal and CPLGetLastErrorMsg gives them back for our exception.
struct QuietGdalErrors {
  QuietGdalErrors() {
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
  }
  ~QuietGdalErrors() { CPLPopErrorHandler(); }
  QuietGdalErrors(const QuietGdalErrors&) = delete;
  QuietGdalErrors& operator=(const QuietGdalErrors&) = delete;
};

std::string LastGdalMessage() {
  const char* message = CPLGetLastErrorMsg();
  return message && *message ? std::string(message) : std::string("no message from GDAL");
}

struct DatasetCloser {
  void operator()(GDALDataset* dataset) const { GDALClose(dataset); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

DatasetPtr Open(const std::string& path, const std::string& driver_name) {
  RegisterDrivers();
  if (!GDALGetDriverByName(driver_name.c_str()))
    throw InputError(path + ": this GDAL build has no " + driver_name + " driver");
  const char* drivers[] = {driver_name.c_str(), nullptr};
  DatasetPtr dataset(static_cast<GDALDataset*>(
      GDALOpenEx(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, drivers, nullptr, nullptr)));
  if (!dataset)
    throw InputError(path + ": GDAL " + driver_name +
                     " driver cannot read it: " + LastGdalMessage());
  return dataset;
}

}  // namespace

GdalBand ReadGdalBand(const std::string& path, const std::string& driver_name, int band) {
  QuietGdalErrors quiet;
  DatasetPtr dataset = Open(path, driver_name);
  GdalBand result;
  result.driver = driver_name;
  result.bands = dataset->GetRasterCount();
  if (band < 1 || band > result.bands)
    throw InputError(path + ": has " + std::to_string(result.bands) + " bands, band " +
                     std::to_string(band) + " asked for");
  GDALRasterBand* raster = dataset->GetRasterBand(band);
  const int width = dataset->GetRasterXSize(), height = dataset->GetRasterYSize();
  result.values.create(height, width, CV_64FC1);
  if (raster->RasterIO(
          GF_Read, 0, 0, width, height, result.values.data, width, height, GDT_Float64, 0, 0) !=
      CE_None) {
    throw InputError(path + ": GDAL cannot read the pixels: " + LastGdalMessage());
  }
  int has = 0;
  const double scale = raster->GetScale(&has);
  if (has) result.scale = scale;
  const double offset = raster->GetOffset(&has);
  if (has) result.offset = offset;
  const double nodata = raster->GetNoDataValue(&has);
  if (has) result.nodata = nodata;
  return result;
}

std::string ReadGdalMetadataDomain(const std::string& path,
                                   const std::string& driver_name,
                                   const std::string& domain) {
  QuietGdalErrors quiet;
  DatasetPtr dataset = Open(path, driver_name);
  char** metadata = dataset->GetMetadata(domain.c_str());
  return metadata && metadata[0] ? std::string(metadata[0]) : std::string();
}

}  // namespace celestim
