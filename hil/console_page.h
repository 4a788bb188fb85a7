// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The console's page (hil/console_page/: console.html, console.js, console.css), embedded in the
// binary when it is built, so that an installed celestim serves it without files beside it.

#include <string_view>

namespace celestim {

// The file's bytes; empty for a name that is not one of the page's files.
std::string_view ConsolePageFile(std::string_view name);

}  // namespace celestim
