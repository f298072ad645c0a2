// Terrain names (lib/terrain/names): the seven kinds' names parse back to their kinds, and lists of them.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/error.hpp"
#include "terrain/terrain.hpp"

using namespace wh::terrain;

TEST(TerrainKind, SevenNamesParseBackToTheirKinds) {
  std::vector<std::string> names;
  for (const Kind& k : all_kinds()) {
    names.push_back(kind_name(k));
    EXPECT_EQ(parse_kind(kind_name(k)), k);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"flat", "stairs-up", "stairs-down", "slope-up", "slope-down", "rough-up",
                                             "rough-down"}));
  EXPECT_THROW(parse_kind("stairs"), wh::UsageError);
  EXPECT_THROW(parse_kind("flat-up"), wh::UsageError);
}

TEST(TerrainKind, ListsOfKindsParseAndPrintBack) {
  const std::vector<Kind> kinds = parse_kinds("flat,stairs-up,rough-down");
  ASSERT_EQ(kinds.size(), 3u);
  EXPECT_EQ(kinds[1], (Kind{Type::Stairs, Direction::Up}));
  EXPECT_EQ(kinds_text(kinds), "flat,stairs-up,rough-down");
  EXPECT_THROW(parse_kinds("flat,"), wh::UsageError);
  EXPECT_THROW(parse_kinds(""), wh::UsageError);
  EXPECT_EQ(type_name(parse_type("slope")), std::string("slope"));
  EXPECT_EQ(direction_name(parse_direction("down")), std::string("down"));
  EXPECT_THROW(parse_direction("sideways"), wh::UsageError);
}
