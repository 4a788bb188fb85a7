// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// FITS (cfitsio), PDS3 and PDS4 (GDAL) readers of mission/mission_image.h.
#include <fitsio.h>
#include <libxml/parser.h>
#include <libxml/tree.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include "core/errors.h"
#include "mission/gdal_raster.h"
#include "mission/mission_image.h"
#include "mission/pvl.h"

namespace celestim {
namespace {

std::string Lowercase(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

std::string Trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t'\"");
  if (first == std::string::npos) return "";
  const auto last = text.find_last_not_of(" \t'\"");
  return text.substr(first, last - first + 1);
}

PixelUnit UnitFromText(const std::string& text) {
  const std::string t = Lowercase(text);
  if (t.empty()) return PixelUnit::kUnknown;
  if (t.find("i/f") != std::string::npos || t == "iof" || t == "reflectance")
    return PixelUnit::kIOverF;
  if (t.find("dn") != std::string::npos || t.find("count") != std::string::npos || t == "adu")
    return PixelUnit::kDn;
  if (t.find("w") != std::string::npos && t.find("sr") != std::string::npos)
    return PixelUnit::kRadiance;
  return PixelUnit::kUnknown;
}

// ---- FITS -----------------------------------------------------------------------------------

[[noreturn]] void FailFits(const std::string& path, int status, const std::string& doing) {
  char text[FLEN_STATUS] = {};
  fits_get_errstatus(status, text);
  std::string stack;
  char message[FLEN_ERRMSG] = {};
  while (fits_read_errmsg(message)) {
    if (!stack.empty()) stack += "; ";
    stack += message;
  }
  throw InputError(path + ": FITS " + doing + ": " + text +
                   (stack.empty() ? "" : " (" + stack + ")"));
}

struct FitsCloser {
  void operator()(fitsfile* file) const {
    int status = 0;
    fits_close_file(file, &status);
  }
};

std::optional<double> KeywordNumber(const std::map<std::string, std::string>& keys,
                                    std::initializer_list<const char*> names) {
  for (const char* name : names) {
    const auto it = keys.find(std::string("FITS/") + name);
    if (it == keys.end()) continue;
    char* end = nullptr;
    const double value = std::strtod(it->second.c_str(), &end);
    if (end != it->second.c_str()) return value;
  }
  return std::nullopt;
}

std::string KeywordText(const std::map<std::string, std::string>& keys,
                        std::initializer_list<const char*> names) {
  for (const char* name : names) {
    const auto it = keys.find(std::string("FITS/") + name);
    if (it != keys.end()) return it->second;
  }
  return "";
}

// ---- PDS3 -----------------------------------------------------------------------------------

bool HasAttachedPds3Label(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[32] = {};
  in.read(head, sizeof head);
  const std::string start(head, static_cast<std::size_t>(in.gcount()));
  return start.rfind("PDS_VERSION_ID", 0) == 0 || start.rfind("ODL_VERSION_ID", 0) == 0 ||
         start.rfind("CCSD", 0) == 0;
}

std::optional<std::string> SiblingWithExtension(const std::string& path,
                                                std::initializer_list<const char*> extensions) {
  for (const char* ext : extensions) {
    std::filesystem::path candidate(path);
    candidate.replace_extension(ext);
    std::error_code ec;
    if (std::filesystem::is_regular_file(candidate, ec)) return candidate.string();
  }
  return std::nullopt;
}

// `name` in `dir`, or the one entry of `dir` whose name equals it ignoring case; `dir / name`
// when there is none (the caller reports it).
std::string FileIgnoringCase(const std::filesystem::path& dir, const std::string& name) {
  std::error_code ec;
  const std::filesystem::path exact = dir / name;
  if (std::filesystem::is_regular_file(exact, ec)) return exact.string();
  const std::string wanted = Lowercase(name);
  for (const auto& entry : std::filesystem::directory_iterator(dir.empty() ? "." : dir, ec)) {
    if (Lowercase(entry.path().filename().string()) == wanted) return entry.path().string();
  }
  return exact.string();
}

// Byte offset of the image and the file holding it, from the ^IMAGE pointer:
//   ^IMAGE = 12 (record, 1-based), ^IMAGE = 2048 <BYTES>, ^IMAGE = ("F.IMG", 3), ^IMAGE = "F.IMG".
struct ImagePointer {
  std::string file;
  std::uintmax_t offset = 0;
  bool detached = false;  // in another file than the label
};

ImagePointer ImageLocation(const PvlNode& label, const std::string& label_path) {
  const PvlKeyword* pointer = label.FindKeyword("^IMAGE");
  if (!pointer) throw InputError(label.Where() + ": missing keyword ^IMAGE");
  const std::vector<std::string>& e = pointer->value.elements;
  std::string file = label_path;
  std::string offset_text;
  if (e.size() == 2) {
    file = e[0], offset_text = e[1];
  } else if (e.size() == 1) {
    const bool numeric = !e[0].empty() && std::isdigit(static_cast<unsigned char>(e[0][0]));
    if (numeric)
      offset_text = e[0];
    else
      file = e[0];
  }
  if (file != label_path) {
    // Labels written on other systems name the file in another case ("F.IMG" for f.img), and
    // some quote it with apostrophes: strip them and match the name case-insensitively.
    if (file.size() >= 2 && file.front() == '\'' && file.back() == '\'') {
      file = file.substr(1, file.size() - 2);
    }
    file = FileIgnoringCase(std::filesystem::path(label_path).parent_path(), file);
  }
  std::uintmax_t offset = 0;
  if (!offset_text.empty()) {
    char* end = nullptr;
    const long long n = std::strtoll(offset_text.c_str(), &end, 10);
    if (end == offset_text.c_str() || *end != '\0' || n < 1)
      throw InputError(label.Where() + ": keyword ^IMAGE offset '" + offset_text +
                       "' is not a positive record or byte number");
    if (Lowercase(pointer->value.unit) == "bytes") {
      offset = std::uintmax_t(n - 1);
    } else {
      offset = std::uintmax_t(n - 1) * std::uintmax_t(label.Integer("RECORD_BYTES"));
    }
  }
  return {file, offset, file != label_path};
}

std::string XmlEscaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// A GDAL VRT that reads band 1 of a PDS3 image where ImageLocation found it, without GDAL's own
// reading of the pointer (which takes an apostrophe-quoted ^IMAGE for an attached image and
// reads the label's bytes as pixels).
std::string RawImageVrt(const PvlNode& object,
                        const ImagePointer& where,
                        long long lines,
                        long long samples,
                        long long bits) {
  const std::string type = object.String("SAMPLE_TYPE");
  const std::string t = Lowercase(type);
  const bool real = t.find("real") != std::string::npos || t.find("float") != std::string::npos;
  const bool unsigned_int = t.find("unsigned") != std::string::npos;
  const bool lsb = t.rfind("lsb", 0) == 0 || t.rfind("pc_", 0) == 0;
  if (t.rfind("vax", 0) == 0)
    throw InputError(object.Where() + ": SAMPLE_TYPE " + type + " is not supported");
  std::string gdal_type;
  if (real) {
    gdal_type = bits == 32 ? "Float32" : bits == 64 ? "Float64" : "";
  } else if (bits == 8) {
    gdal_type = unsigned_int ? "Byte" : "";
  } else if (bits == 16 || bits == 32) {
    gdal_type = (unsigned_int ? "UInt" : "Int") + std::to_string(bits);
  }
  if (gdal_type.empty()) {
    throw InputError(object.Where() + ": SAMPLE_TYPE " + type + " with SAMPLE_BITS " +
                     std::to_string(bits) + " is not supported");
  }
  const long long prefix =
      static_cast<long long>(object.OptionalNumber("LINE_PREFIX_BYTES").value_or(0));
  const long long suffix =
      static_cast<long long>(object.OptionalNumber("LINE_SUFFIX_BYTES").value_or(0));
  const long long pixel_bytes = bits / 8;
  return "<VRTDataset rasterXSize=\"" + std::to_string(samples) + "\" rasterYSize=\"" +
         std::to_string(lines) + "\"><VRTRasterBand dataType=\"" + gdal_type +
         "\" band=\"1\" subClass=\"VRTRawRasterBand\"><SourceFilename relativeToVRT=\"0\">" +
         XmlEscaped(where.file) + "</SourceFilename><ImageOffset>" +
         std::to_string(where.offset + static_cast<std::uintmax_t>(prefix)) +
         "</ImageOffset><PixelOffset>" + std::to_string(pixel_bytes) +
         "</PixelOffset><LineOffset>" + std::to_string(prefix + samples * pixel_bytes + suffix) +
         "</LineOffset><ByteOrder>" + (lsb ? "LSB" : "MSB") +
         "</ByteOrder></VRTRasterBand></VRTDataset>";
}

}  // namespace

MissionImage ReadFitsImage(const std::string& path) {
  int status = 0;
  fitsfile* raw = nullptr;
  // cfitsio may leave the file open when it opens it but finds no image in it: close it whatever
  // the status says.
  const int open_status = fits_open_image(&raw, path.c_str(), READONLY, &status);
  std::unique_ptr<fitsfile, FitsCloser> file(raw);
  if (open_status) FailFits(path, status, "open");
  MissionImage image;
  image.path = path;
  image.metadata.format = "FITS";
  int num_keys = 0;
  if (fits_get_hdrspace(raw, &num_keys, nullptr, &status)) FailFits(path, status, "header");
  for (int k = 1; k <= num_keys; ++k) {
    char name[FLEN_KEYWORD] = {}, value[FLEN_VALUE] = {}, comment[FLEN_COMMENT] = {};
    if (fits_read_keyn(raw, k, name, value, comment, &status)) FailFits(path, status, "header");
    if (*name) image.metadata.keywords[std::string("FITS/") + name] = Trim(value);
  }
  int naxis = 0, bitpix = 0;
  long naxes[3] = {0, 0, 0};
  if (fits_get_img_param(raw, 3, &bitpix, &naxis, naxes, &status))
    FailFits(path, status, "image size");
  if (naxis < 2)
    throw InputError(path + ": FITS keyword NAXIS = " + std::to_string(naxis) +
                     ", expected a 2-D image (NAXIS ≥ 2)");
  if (naxes[0] < 1 || naxes[1] < 1 || naxes[0] > 1 << 16 || naxes[1] > 1 << 16)
    throw InputError(path + ": FITS keywords NAXIS1 = " + std::to_string(naxes[0]) +
                     ", NAXIS2 = " + std::to_string(naxes[1]) + ": not a usable image size");
  image.pixels.create(static_cast<int>(naxes[1]), static_cast<int>(naxes[0]), CV_32FC1);
  long first[3] = {1, 1, 1};
  float nan = std::numeric_limits<float>::quiet_NaN();
  int any_null = 0;
  if (fits_read_pix(raw,
                    TFLOAT,
                    first,
                    static_cast<LONGLONG>(naxes[0]) * naxes[1],
                    &nan,
                    image.pixels.ptr<float>(),
                    &any_null,
                    &status))
    FailFits(path, status, "pixels");
  const auto& keys = image.metadata.keywords;
  // FITS rows run bottom-up (NAXIS2 increases upwards in the standard display convention);
  // the stored order is kept, as mission pipelines write their frames in detector order.
  image.unit = UnitFromText(KeywordText(keys, {"BUNIT"}));
  const double bzero = KeywordNumber(keys, {"BZERO"}).value_or(0.0);
  const double bscale = KeywordNumber(keys, {"BSCALE"}).value_or(1.0);
  if (bscale == 1.0 && (bitpix == BYTE_IMG || (bitpix == SHORT_IMG && bzero == 32768.0)))
    image.full_scale = bitpix == BYTE_IMG ? 255.0 : 65535.0;
  if (image.unit == PixelUnit::kUnknown && bitpix > 0) image.unit = PixelUnit::kDn;
  MissionMetadata& meta = image.metadata;
  meta.mission = KeywordText(keys, {"MISSION", "TELESCOP"});
  meta.spacecraft = KeywordText(keys, {"SPACECRA", "TELESCOP", "MISSION"});
  meta.instrument = KeywordText(keys, {"INSTRUME"});
  meta.target = KeywordText(keys, {"TARGET", "OBJECT"});
  const std::string date = KeywordText(keys, {"DATE-OBS", "DATE_OBS", "DATE-BEG"});
  if (!date.empty()) meta.utc = date, meta.utc_source = "FITS DATE-OBS";
  meta.exposure_s = KeywordNumber(keys, {"EXPTIME", "EXPOSURE", "EXP_TIME"});
  return image;
}

MissionImage ReadPds3Image(const std::string& path) {
  std::string label_path = path;
  if (Lowercase(std::filesystem::path(path).extension().string()) != ".lbl" &&
      !HasAttachedPds3Label(path)) {
    const std::optional<std::string> detached = SiblingWithExtension(path, {".lbl", ".LBL"});
    if (!detached)
      throw InputError(path +
                       ": no attached PDS3 label (PDS_VERSION_ID) and no detached "
                       ".lbl beside it");
    label_path = *detached;
  }
  const PvlNode label = ReadPvlFile(label_path, 1 << 20);
  const PvlNode& object = label.Child("IMAGE");
  const long long lines = object.Integer("LINES");
  const long long samples = object.Integer("LINE_SAMPLES");
  const long long bits = object.Integer("SAMPLE_BITS");
  const std::string sample_type = object.String("SAMPLE_TYPE");
  const long long bands = object.OptionalNumber("BANDS").value_or(1.0);
  if (lines < 1 || samples < 1 || (bits != 8 && bits != 16 && bits != 32 && bits != 64))
    throw InputError(object.Where() + ": LINES = " + std::to_string(lines) +
                     ", LINE_SAMPLES = " + std::to_string(samples) +
                     ", SAMPLE_BITS = " + std::to_string(bits) + " do not describe an image");
  const ImagePointer where = ImageLocation(label, label_path);
  const std::string& data_file = where.file;
  const std::uintmax_t offset = where.offset;
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(data_file, ec);
  if (ec) throw InputError(label_path + ": ^IMAGE file " + data_file + " cannot be read");
  const std::uintmax_t needed =
      offset + std::uintmax_t(lines * samples * bands) * std::uintmax_t(bits / 8);
  if (needed > size)
    throw InputError(data_file + ": the label needs " + std::to_string(needed) +
                     " bytes (offset + LINES × LINE_SAMPLES × SAMPLE_BITS/8) but the file has " +
                     std::to_string(size) + ": truncated image");

  // A detached image is read where this reader found it (band 1 of a band-sequential file);
  // an attached one, and other band layouts, through GDAL's PDS driver.
  const bool band_sequential =
      bands == 1 ||
      Lowercase(object.OptionalString("BAND_STORAGE_TYPE").value_or("BAND_SEQUENTIAL")) ==
          "band_sequential";
  const GdalBand band =
      where.detached && band_sequential
          ? ReadGdalBand(RawImageVrt(object, where, lines, samples, bits), "VRT", 1)
          : ReadGdalBand(label_path, "PDS", 1);
  const double scale = object.OptionalNumber("SCALING_FACTOR").value_or(1.0);
  const double add = object.OptionalNumber("OFFSET").value_or(0.0);
  std::vector<double> special;
  for (const char* key : {"MISSING_CONSTANT", "INVALID_CONSTANT", "NULL_CONSTANT"}) {
    if (const std::optional<double> v = object.OptionalNumber(key)) special.push_back(*v);
  }
  MissionImage image;
  image.path = path;
  image.pixels.create(band.values.rows, band.values.cols, CV_32FC1);
  for (int r = 0; r < band.values.rows; ++r) {
    for (int c = 0; c < band.values.cols; ++c) {
      const double stored = band.values.at<double>(r, c);
      const bool is_special = std::find(special.begin(), special.end(), stored) != special.end();
      image.pixels.at<float>(r, c) = is_special ? std::numeric_limits<float>::quiet_NaN()
                                                : static_cast<float>(add + scale * stored);
    }
  }
  MissionMetadata& meta = image.metadata;
  meta.format = "PDS3";
  std::map<std::string, std::string> keys;
  for (const PvlKeyword& k : label.keywords) {
    std::string text;
    for (std::size_t i = 0; i < k.value.elements.size(); ++i)
      text += (i ? ", " : "") + k.value.elements[i];
    if (!k.value.unit.empty()) text += " <" + k.value.unit + ">";
    meta.keywords[k.name] = text;
  }
  image.unit = UnitFromText(object.OptionalString("UNIT").value_or(""));
  if (image.unit == PixelUnit::kUnknown && sample_type.find("REAL") == std::string::npos)
    image.unit = PixelUnit::kDn;
  if (scale == 1.0 && add == 0.0 && sample_type.find("REAL") == std::string::npos &&
      sample_type.find("UNSIGNED") != std::string::npos)
    image.full_scale = std::exp2(double(bits)) - 1;
  meta.mission = label.OptionalString("MISSION_NAME").value_or("");
  meta.spacecraft = label.OptionalString("SPACECRAFT_NAME")
                        .value_or(label.OptionalString("INSTRUMENT_HOST_NAME").value_or(""));
  meta.instrument = label.OptionalString("INSTRUMENT_ID").value_or("");
  meta.target = label.OptionalString("TARGET_NAME").value_or("");
  meta.utc = label.OptionalString("START_TIME");
  if (meta.utc) meta.utc_source = "label";
  if (label.Has("EXPOSURE_DURATION")) {
    const double value = label.Number("EXPOSURE_DURATION");
    const std::string unit = Lowercase(label.FindKeyword("EXPOSURE_DURATION")->value.unit);
    if (unit == "ms" || unit == "msec" || unit == "millisecond" || unit == "milliseconds") {
      meta.exposure_s = value * 1e-3;
    } else if (unit == "us" || unit == "microsecond" || unit == "microseconds") {
      meta.exposure_s = value * 1e-6;
    } else if (unit.empty() || unit == "s" || unit == "sec" || unit == "second" ||
               unit == "seconds") {
      meta.exposure_s = value;
    } else {
      throw InputError(label_path + ": keyword EXPOSURE_DURATION unit <" +
                       label.FindKeyword("EXPOSURE_DURATION")->value.unit +
                       "> is not a time unit (s, ms, us)");
    }
  }
  return image;
}

namespace {

// The text of the first element <name …>text</…> (or <ns:name …> with `any_prefix`) in `xml`,
// "" when there is none. A plain scan, not std::regex: libstdc++'s regex recurses per character
// and overflows the stack on long values.
std::string XmlElementText(const std::string& xml, const std::string& name, bool any_prefix) {
  for (std::size_t at = xml.find('<'); at != std::string::npos; at = xml.find('<', at + 1)) {
    std::size_t p = at + 1;
    if (any_prefix) {
      std::size_t q = p;
      while (q < xml.size() &&
             (std::isalnum(static_cast<unsigned char>(xml[q])) || xml[q] == '_')) {
        ++q;
      }
      if (q < xml.size() && xml[q] == ':') p = q + 1;
    }
    if (xml.compare(p, name.size(), name) != 0) continue;
    const std::size_t after = p + name.size();
    // The name must end here: <name>, <name attr…>, not <name_other>.
    if (after >= xml.size() ||
        (xml[after] != '>' && !std::isspace(static_cast<unsigned char>(xml[after])))) {
      continue;
    }
    const std::size_t open_end = xml.find('>', after);
    if (open_end == std::string::npos) return "";
    const std::size_t close = xml.find('<', open_end + 1);
    if (close == std::string::npos || xml.compare(close, 2, "</") != 0) continue;
    return xml.substr(open_end + 1, close - open_end - 1);
  }
  return "";
}

}  // namespace

namespace {

// Every element of a PDS4 label that holds text, as "PDS4/<element names from the root's child
// down>" → text (plus " <unit>" when the element has a unit attribute). A repeated path keeps
// its first value. Namespace prefixes are dropped.
void FlattenXml(xmlNode* node, const std::string& prefix, std::map<std::string, std::string>* out) {
  for (xmlNode* child = node->children; child; child = child->next) {
    if (child->type != XML_ELEMENT_NODE) continue;
    const std::string path = prefix + "/" + reinterpret_cast<const char*>(child->name);
    bool has_element = false;
    for (xmlNode* c = child->children; c; c = c->next) has_element |= c->type == XML_ELEMENT_NODE;
    if (has_element) {
      FlattenXml(child, path, out);
      continue;
    }
    xmlChar* content = xmlNodeGetContent(child);
    std::string text = content ? Trim(reinterpret_cast<const char*>(content)) : "";
    xmlFree(content);
    if (xmlChar* unit = xmlGetProp(child, reinterpret_cast<const xmlChar*>("unit"))) {
      text += std::string(" <") + reinterpret_cast<const char*>(unit) + ">";
      xmlFree(unit);
    }
    out->emplace(path, text);
  }
}

void Pds4Keywords(const std::string& xml, const std::string& path, MissionMetadata* meta) {
  if (xml.empty()) return;
  xmlDoc* doc = xmlReadMemory(xml.data(),
                              static_cast<int>(xml.size()),
                              path.c_str(),
                              nullptr,
                              XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING);
  if (!doc) throw InputError(path + ": the PDS4 label is not well-formed XML");
  std::unique_ptr<xmlDoc, void (*)(xmlDoc*)> owner(doc, xmlFreeDoc);
  if (xmlNode* root = xmlDocGetRootElement(doc)) FlattenXml(root, "PDS4", &meta->keywords);
}

}  // namespace

MissionImage ReadPds4Image(const std::string& path) {
  const GdalBand band = ReadGdalBand(path, "PDS4", 1);
  MissionImage image;
  image.path = path;
  image.metadata.format = "PDS4";
  band.values.convertTo(image.pixels, CV_32F, band.scale, band.offset);
  if (band.nodata)
    image.pixels.setTo(std::numeric_limits<float>::quiet_NaN(), band.values == *band.nodata);
  const std::string xml = ReadGdalMetadataDomain(path, "PDS4", "xml:PDS4");
  auto tag = [&](const std::string& name) { return Trim(XmlElementText(xml, name, true)); };
  auto section_tag = [&](const std::string& section, const std::string& name) -> std::string {
    const auto at = xml.find("<" + section);
    if (at == std::string::npos) return "";
    return Trim(XmlElementText(xml.substr(at, 4000), name, false));
  };
  MissionMetadata& meta = image.metadata;
  const std::string start = tag("start_date_time");
  if (!start.empty()) meta.utc = start, meta.utc_source = "label";
  meta.target = section_tag("Target_Identification", "name");
  meta.mission = section_tag("Investigation_Area", "name");
  meta.spacecraft = section_tag("Observing_System_Component", "name");
  image.unit = UnitFromText(section_tag("Element_Array", "unit"));
  if (image.unit == PixelUnit::kUnknown) image.unit = PixelUnit::kDn;
  Pds4Keywords(xml, path, &meta);
  if (band.scale == 1.0 && band.offset == 0.0) {
    const std::string type = section_tag("Element_Array", "data_type");
    if (type == "UnsignedByte") image.full_scale = 255.0;
    if (type == "UnsignedLSB2" || type == "UnsignedMSB2") image.full_scale = 65535.0;
  }
  return image;
}

}  // namespace celestim
