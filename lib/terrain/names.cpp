// The names of terrain types, directions and the seven kinds, and their parsers: the one spelling every program
// and stream uses.
#include <algorithm>

#include "core/text.hpp"
#include "core/error.hpp"
#include "terrain/terrain.hpp"

namespace wh::terrain {

const char* type_name(Type t) {
  switch (t) {
    case Type::Flat: return "flat";
    case Type::Stairs: return "stairs";
    case Type::Slope: return "slope";
    case Type::Rough: return "rough";
  }
  return "flat";
}

const char* direction_name(Direction d) {
  switch (d) {
    case Direction::None: return "none";
    case Direction::Up: return "up";
    case Direction::Down: return "down";
  }
  return "none";
}

Type parse_type(const std::string& s) {
  if (s == "flat") return Type::Flat;
  if (s == "stairs") return Type::Stairs;
  if (s == "slope") return Type::Slope;
  if (s == "rough") return Type::Rough;
  throw UsageError("unknown terrain type '" + s + "': expected flat, stairs, slope or rough");
}

Direction parse_direction(const std::string& s) {
  if (s == "up") return Direction::Up;
  if (s == "down") return Direction::Down;
  if (s == "none") return Direction::None;
  throw UsageError("unknown direction '" + s + "': expected up or down (none for flat)");
}

const std::array<Kind, kKindCount>& all_kinds() {
  static const std::array<Kind, kKindCount> kinds{{{Type::Flat, Direction::None},
                                                   {Type::Stairs, Direction::Up},
                                                   {Type::Stairs, Direction::Down},
                                                   {Type::Slope, Direction::Up},
                                                   {Type::Slope, Direction::Down},
                                                   {Type::Rough, Direction::Up},
                                                   {Type::Rough, Direction::Down}}};
  return kinds;
}

std::string kind_name(Kind k) {
  if (k.type == Type::Flat || k.direction == Direction::None) return type_name(k.type);
  return std::string(type_name(k.type)) + "-" + direction_name(k.direction);
}

int kind_index(Kind k) {
  const auto& kinds = all_kinds();
  const auto it = std::find(kinds.begin(), kinds.end(), k);
  return it == kinds.end() ? -1 : static_cast<int>(it - kinds.begin());
}

Kind parse_kind(const std::string& s) {
  for (const Kind& k : all_kinds())
    if (kind_name(k) == s) return k;
  std::string names;
  for (const Kind& k : all_kinds()) names += (names.empty() ? "" : ", ") + kind_name(k);
  throw UsageError("unknown terrain kind '" + s + "': expected one of " + names);
}

std::vector<Kind> parse_kinds(const std::string& list) {
  std::vector<Kind> out;
  for (const std::string& name : split_list(list)) out.push_back(parse_kind(name));
  return out;
}

std::string kinds_text(const std::vector<Kind>& kinds) {
  std::string out;
  for (const Kind& k : kinds) out += (out.empty() ? "" : ",") + kind_name(k);
  return out;
}

}  // namespace wh::terrain
