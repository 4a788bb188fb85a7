// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// The docs' label table is the catalogue's: a label added, renamed or retyped in the catalogue
// without regenerating docs/config.md fails here.
#include "core/label_catalog.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace celestim {
namespace {

TEST(LabelCatalog, DocsHoldTheTableWrittenFromTheCatalogue) {
  const std::string path = std::string(CELESTIM_SOURCE_DIR) + "/docs/config.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream text;
  text << in.rdbuf();
  const std::string docs = text.str();
  const std::string begin = "<!-- label table:";
  const std::string end = "<!-- end of label table -->";
  const std::size_t start = docs.find('\n', docs.find(begin));
  const std::size_t stop = docs.find(end);
  ASSERT_NE(docs.find(begin), std::string::npos) << path << " has no generated label table";
  ASSERT_NE(stop, std::string::npos);
  EXPECT_EQ(docs.substr(start + 1, stop - start - 1), LabelCatalogMarkdown())
      << "regenerate the table with `celestim labels --markdown`";
}

TEST(LabelCatalog, TableHasOneRowPerLabelWithItsFilesAndTypes) {
  const std::string table = LabelCatalogMarkdown();
  std::size_t rows = 0;
  for (std::size_t at = table.find("\n| `"); at != std::string::npos;
       at = table.find("\n| `", at + 1))
    ++rows;
  EXPECT_EQ(rows, LabelCatalog().size() + 1);  // and l1
  EXPECT_NE(table.find("`labels/mask_lit/<body>/NNNNNN.png` (PNG, 8-bit)"), std::string::npos);
  EXPECT_NE(table.find("`labels/longitude/NNNNNN.tiff` (TIFF, float32), "
                       "`labels/latitude/NNNNNN.tiff` (TIFF, float32)"),
            std::string::npos);
  EXPECT_NE(table.find("`labels/normal_camera/NNNNNN.tiff` (TIFF, float32, 3 channels)"),
            std::string::npos);
  EXPECT_NE(table.find("`labels/instance/NNNNNN.png` (PNG, 16-bit)"), std::string::npos);
}

}  // namespace
}  // namespace celestim
