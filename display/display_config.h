// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The bench's display settings as a JSON file (docs/display.md has the format). Every field is
// optional; errors are ConfigErrors naming the file, the field and the value, and unknown
// (misspelt) fields are errors too.

#include <string>

#include "display/display.h"

namespace celestim {

DisplayOptions LoadDisplayConfig(const std::string& path);
DisplayOptions ParseDisplayConfig(const std::string& json_text, const std::string& source_name);

}  // namespace celestim
