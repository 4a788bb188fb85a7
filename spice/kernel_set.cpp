// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT

#include "spice/kernel_set.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/errors.h"
#include "spice/daf.h"

namespace celestim::spice {
namespace {

struct NamedBody {
  const char* name;
  int id;
};
// NAIF's ids of the bodies a navigation scene most often names (NAIF IDs required reading).
constexpr NamedBody kBodies[] = {
    {"SOLAR SYSTEM BARYCENTER", 0},
    {"SSB", 0},
    {"MERCURY BARYCENTER", 1},
    {"VENUS BARYCENTER", 2},
    {"EARTH BARYCENTER", 3},
    {"EMB", 3},
    {"EARTH MOON BARYCENTER", 3},
    {"MARS BARYCENTER", 4},
    {"JUPITER BARYCENTER", 5},
    {"SATURN BARYCENTER", 6},
    {"URANUS BARYCENTER", 7},
    {"NEPTUNE BARYCENTER", 8},
    {"PLUTO BARYCENTER", 9},
    {"SUN", 10},
    {"MERCURY", 199},
    {"VENUS", 299},
    {"EARTH", 399},
    {"MOON", 301},
    {"MARS", 499},
    {"PHOBOS", 401},
    {"DEIMOS", 402},
    {"JUPITER", 599},
    {"IO", 501},
    {"EUROPA", 502},
    {"GANYMEDE", 503},
    {"CALLISTO", 504},
    {"SATURN", 699},
    {"TITAN", 606},
    {"ENCELADUS", 602},
    {"URANUS", 799},
    {"NEPTUNE", 899},
    {"PLUTO", 999},
    {"CHARON", 901},
    {"CERES", 2000001},
    {"VESTA", 2000004},
    {"EROS", 2000433},
    {"ITOKAWA", 2025143},
    {"BENNU", 2101955},
    {"RYUGU", 2162173},
    {"DIDYMOS", 2065803},
    {"DIMORPHOS", 920065803},
    {"67P/CHURYUMOV-GERASIMENKO (1969 R1)", 1000012},
    {"DAWN", -203},
    {"HAYABUSA", -130},
    {"SELENE", -131},
    {"KAGUYA", -131},
    {"LRO", -85},
    {"MRO", -74},
    {"OSIRIS-REX", -64},
    {"ORX", -64},
    {"ROSETTA", -226},
    {"HAYABUSA2", -37},
};

std::string Canonical(const std::string& name) {
  std::string out;
  bool space = false;
  for (const char c : name) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  return out;
}

bool IsDafFile(const std::string& path, std::string& kind) {
  std::ifstream in(path, std::ios::binary);
  char head[16] = {};
  in.read(head, sizeof(head));
  const std::string text(head, static_cast<std::size_t>(in.gcount()));
  if (text.rfind("DAFETF", 0) == 0) {
    kind = "transfer";
    return true;
  }
  if (text.rfind("DAF/", 0) == 0 || text.rfind("NAIF/DAF", 0) == 0) {
    kind = "binary";
    return true;
  }
  return false;
}

}  // namespace

void KernelSet::Load(const std::string& path) { LoadOne(path, 0); }

void KernelSet::LoadOne(const std::string& path, int depth) {
  if (depth > 8) throw InputError(path + ": meta-kernels nested more than 8 deep");
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error))
    throw MissingFileError(path + ": no such kernel file");
  std::string form;
  if (IsDafFile(path, form)) {
    DafFile file = ReadDaf(path);
    if (file.kind == "SPK") {
      ephemeris_.Add(SpkSegments(file));
    } else if (file.kind == "CK") {
      for (CkSegment& segment : CkSegments(file)) ck_segments_.push_back(std::move(segment));
    } else if (file.kind == "PCK") {
      for (const DafArray& array : file.arrays) {
        SpkSegment segment;
        segment.file = path;
        segment.name = array.name;
        segment.start_et = array.doubles.at(0);
        segment.stop_et = array.doubles.at(1);
        segment.target = array.ints.at(0);
        segment.center = array.ints.at(1);
        segment.type = array.ints.at(2);
        segment.frame = 1;
        segment.data = array.data;
        if (segment.type != 2) {
          throw InputError(path + ": binary PCK segment '" + array.name + "' is of type " +
                           std::to_string(segment.type) +
                           "; type 2 (Chebyshev angles) is supported");
        }
        pck_segments_.push_back(std::move(segment));
      }
    } else {
      notes_.push_back(path + ": a " + file.kind +
                       " kernel; celestim reads SPK, LSK and text kernels so far, so orientations "
                       "from it are not available");
    }
    loaded_.push_back(path);
    return;
  }
  KernelPool kernel;
  kernel.LoadTextKernel(path);
  if (!kernel.HasDataSection()) {
    throw InputError(path +
                     ": neither a DAF kernel (binary or transfer format) nor a text kernel with a "
                     "\\begindata section");
  }
  if (kernel.Has("KERNELS_TO_LOAD")) {
    LoadMetaKernel(path, kernel, depth);
    loaded_.push_back(path);
    return;
  }
  pool_.LoadTextKernel(path);
  leap_seconds_.reset();  // rebuilt from the pool's values when next asked
  clocks_.clear();
  loaded_.push_back(path);
}

void KernelSet::LoadMetaKernel(const std::string& path, const KernelPool& meta, int depth) {
  const std::vector<std::string> values = meta.Strings("PATH_VALUES");
  const std::vector<std::string> symbols = meta.Strings("PATH_SYMBOLS");
  if (values.size() != symbols.size()) {
    throw InputError(path + ": PATH_VALUES has " + std::to_string(values.size()) +
                     " entries and PATH_SYMBOLS " + std::to_string(symbols.size()));
  }
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  for (std::string name : meta.Strings("KERNELS_TO_LOAD")) {
    for (std::size_t i = 0; i < symbols.size(); ++i) {
      const std::string symbol = "$" + symbols[i];
      for (std::size_t at = name.find(symbol); at != std::string::npos;
           at = name.find(symbol, at)) {
        name.replace(at, symbol.size(), values[i]);
        at += values[i].size();
      }
    }
    if (name.find('$') != std::string::npos) {
      throw InputError(path + ": KERNELS_TO_LOAD entry '" + name +
                       "' has a $symbol PATH_SYMBOLS does not define");
    }
    std::filesystem::path file(name);
    if (file.is_relative()) file = folder / file;
    LoadOne(file.lexically_normal().string(), depth + 1);
  }
}

std::string KernelSet::LoadedText() const {
  std::string text;
  for (const std::string& path : loaded_) {
    text += (text.empty() ? "" : ", ") + std::filesystem::path(path).filename().string();
  }
  return text.empty() ? "no kernel" : text;
}

const LeapSeconds& KernelSet::leap_seconds() const {
  if (!leap_seconds_) {
    if (!pool_.Has("DELTET/DELTA_AT")) {
      throw InputError("no leap-seconds kernel is loaded (loaded: " + LoadedText() +
                       "): UTC times need one (e.g. naif0012.tls)");
    }
    try {
      leap_seconds_ = LeapSeconds::FromPool(pool_);
    } catch (const InputError& e) {
      throw InputError(std::string(e.what()) + " (loaded: " + LoadedText() + ")");
    }
  }
  return *leap_seconds_;
}

const SpacecraftClock& KernelSet::Clock(int clock_id) const {
  auto it = clocks_.find(clock_id);
  if (it == clocks_.end()) {
    try {
      it = clocks_.emplace(clock_id, SpacecraftClock::FromPool(pool_, clock_id, leap_seconds()))
               .first;
    } catch (const InputError& e) {
      throw InputError(std::string(e.what()) + " (loaded: " + LoadedText() + ")");
    }
  }
  return it->second;
}

int KernelSet::BodyId(const std::string& name_or_id, const std::string& source) const {
  char* end = nullptr;
  const long id = std::strtol(name_or_id.c_str(), &end, 10);
  if (!name_or_id.empty() && *end == '\0') return IntegerValue(static_cast<double>(id), source);
  const std::string wanted = Canonical(name_or_id);
  // Text kernels first: later definitions take priority, as in SPICE.
  const std::vector<std::string> names = pool_.Strings("NAIF_BODY_NAME");
  const std::vector<double> codes = pool_.Numbers("NAIF_BODY_CODE");
  for (std::size_t i = std::min(names.size(), codes.size()); i-- > 0;) {
    if (Canonical(names[i]) == wanted)
      return IntegerValue(
          codes[i],
          pool_.Find("NAIF_BODY_CODE")->source + ": NAIF_BODY_CODE of '" + names[i] + "'");
  }
  for (const NamedBody& body : kBodies) {
    if (wanted == body.name) return body.id;
  }
  throw InputError(
      source + ": no body named '" + name_or_id +
      "' (give its NAIF id, or load a kernel with NAIF_BODY_NAME / NAIF_BODY_CODE; loaded: " +
      LoadedText() + ")");
}

std::string KernelSet::BodyName(int id) const {
  const std::vector<std::string> names = pool_.Strings("NAIF_BODY_NAME");
  const std::vector<double> codes = pool_.Numbers("NAIF_BODY_CODE");
  for (std::size_t i = std::min(names.size(), codes.size()); i-- > 0;) {
    if (codes[i] == id) return names[i];
  }
  for (const NamedBody& body : kBodies) {
    if (body.id == id) return body.name;
  }
  return std::to_string(id);
}

double KernelSet::EtFromText(const std::string& text, const std::string& source) const {
  std::string t = text;
  const std::string upper = Canonical(t);
  if (upper.rfind("ET ", 0) == 0 || upper.rfind("TDB ", 0) == 0) t = t.substr(t.find(' ') + 1);
  char* end = nullptr;
  const double et = std::strtod(t.c_str(), &end);
  if (!t.empty() && *end == '\0' && std::isfinite(et)) return et;
  return leap_seconds().EtFromUtc(text, source);
}

std::vector<std::string> KernelFilesIn(const std::string& directory) {
  static const std::set<std::string> kExtensions = {
      ".bsp", ".xsp", ".bc", ".xc", ".bpc", ".xpc", ".tls", ".tsc", ".tf", ".ti", ".tpc"};
  std::vector<std::string> generic, files;
  for (const auto& entry : std::filesystem::directory_iterator(directory)) {
    std::string ext = entry.path().extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (!kExtensions.count(ext)) continue;
    (entry.path().filename().string().rfind("pck0", 0) == 0 ? generic : files)
        .push_back(entry.path().string());
  }
  std::sort(generic.begin(), generic.end());
  std::sort(files.begin(), files.end());
  generic.insert(generic.end(), files.begin(), files.end());
  return generic;
}

}  // namespace celestim::spice
