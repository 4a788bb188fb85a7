// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// PVL / ODL labels: the text labels of ISIS cubes and PDS3 products.
//
//   Object = IsisCube            OBJECT = IMAGE            (names are case-insensitive)
//     Group = Instrument           LINES = 1024
//       ExposureDuration = 0.0043 <Sec>
//       Radii = (0.28, 0.27, 0.25)
//     End_Group                  END_OBJECT = IMAGE
//   End_Object                 END
//
// Values keep their text and unit; arrays are split into elements; quoted strings lose their
// quotes; a value continued on the next line by a trailing '-' (ISIS wraps long names so) is
// joined. Lookups throw InputError naming the file and the keyword path.

#include <optional>
#include <string>
#include <vector>

namespace celestim {

struct PvlValue {
  std::vector<std::string> elements;  // one for a scalar, several for "(a, b, c)"
  std::string unit;                   // "Sec" from "<Sec>", "" when none
  bool is_array = false;
};

struct PvlKeyword {
  std::string name;
  PvlValue value;
};

struct PvlNode {
  std::string kind;  // "Object", "Group" or "" for the root
  std::string name;
  std::vector<PvlKeyword> keywords;
  std::vector<PvlNode> children;
  std::string path;    // e.g. "IsisCube/Core/Pixels", for messages
  std::string source;  // the file, for messages

  // Case-insensitive lookups.
  const PvlKeyword* FindKeyword(const std::string& name) const;
  const PvlNode* FindChild(const std::string& name) const;
  // Every child called `name` (e.g. all "Table" objects).
  std::vector<const PvlNode*> Children(const std::string& kind_or_name) const;
  bool Has(const std::string& name) const { return FindKeyword(name) != nullptr; }

  // Throw InputError "<file>: <path>: missing keyword <name>" or naming the bad value.
  const PvlNode& Child(const std::string& name) const;
  std::string String(const std::string& name) const;
  double Number(const std::string& name) const;
  long long Integer(const std::string& name) const;
  std::vector<double> Numbers(const std::string& name) const;
  std::optional<double> OptionalNumber(const std::string& name) const;
  std::optional<std::string> OptionalString(const std::string& name) const;
  // Where an error message points: "<file>: <path>".
  std::string Where() const;
};

// Parses a label. `text` may continue past the label (attached binary data): parsing stops at
// the END statement. Throws InputError naming `source` and the line for malformed text.
PvlNode ParsePvl(const std::string& text, const std::string& source);

// Reads the label at the start of a file (up to `max_bytes`). Throws InputError.
PvlNode ReadPvlFile(const std::string& path, std::size_t max_bytes = 1 << 20);

}  // namespace celestim
