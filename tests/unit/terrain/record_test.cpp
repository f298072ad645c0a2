// Terrain records (lib/terrain/record): round trips keep every field, the fields other programs rely on, and bad
// records fail with one-line errors naming the record and field.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "core/error.hpp"
#include "terrain/terrain.hpp"
#include "terrain_test_util.hpp"

using namespace wh::terrain;
using terrain_test::expect_same;
using terrain_test::grid_of;
using terrain_test::shipped_levels;

namespace {

Piece round_trip(const Piece& p) {
  std::string bytes = to_record(p).bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  return from_record(wh::io::Fields(oh.get(), "rec"));
}

msgpack::object* field(msgpack::object& map, const std::string& key) {
  for (uint32_t i = 0; i < map.via.map.size; ++i) {
    msgpack::object_kv& kv = map.via.map.ptr[i];
    if (std::string(kv.key.via.str.ptr, kv.key.via.str.size) == key) return &kv.val;
  }
  return nullptr;
}

void drop(msgpack::object& map, const std::string& key) {
  auto& m = map.via.map;
  for (uint32_t i = 0; i < m.size; ++i)
    if (std::string(m.ptr[i].key.via.str.ptr, m.ptr[i].key.via.str.size) == key) {
      m.ptr[i] = m.ptr[m.size - 1];
      --m.size;
      return;
    }
}

// from_record's message after `edit` changed a valid record's object tree ("" if it was accepted).
std::string error_after(const Piece& p, const std::function<void(msgpack::object&, msgpack::zone&)>& edit) {
  std::string bytes = to_record(p).bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  // The unpacked tree lives in the handle's zone, so it may be edited in place; new strings go there too.
  msgpack::object& copy = const_cast<msgpack::object&>(oh.get());
  edit(copy, *oh.zone());
  try {
    from_record(wh::io::Fields(copy, "in.mp: byte 1234"));
  } catch (const wh::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(TerrainRecord, RoundTripKeepsEveryField) {
  for (Type t : {Type::Flat, Type::Stairs, Type::Slope, Type::Rough}) {
    TerrainSet set = generate_grid(grid_of(t, t == Type::Flat ? Direction::None : Direction::Down, 3, 2), shipped_levels());
    for (const Piece& p : set.pieces) expect_same(p, round_trip(p));
  }
  CourseSpec c = parse_course("flat@2,stairs-up:6@3,slope-down:8@2,rough-up:3@2");
  for (const Piece& p : generate_course(c, shipped_levels()).pieces) expect_same(p, round_trip(p));
}

TEST(TerrainRecord, FieldsOtherProgramsRelyOn) {
  TerrainSet set = generate_grid(grid_of(Type::Rough, Direction::Up, 2, 2), shipped_levels());
  std::string bytes = to_record(set.pieces[3]).bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  wh::io::Fields f(oh.get(), "rec");
  EXPECT_EQ(f.string("kind"), "tile");
  EXPECT_EQ(f.integer("index"), 3);
  EXPECT_EQ(f.integer("row"), 1);
  EXPECT_EQ(f.integer("col"), 1);
  EXPECT_EQ(f.string("type"), "rough");
  EXPECT_EQ(f.string("direction"), "up");
  EXPECT_EQ(f.integer("level"), 2);
  EXPECT_DOUBLE_EQ(f.number("slope_deg"), 2.87);
  EXPECT_DOUBLE_EQ(f.number("rough_amplitude"), 0.05);
  EXPECT_FALSE(f.has("step_height"));
  EXPECT_EQ(f.numbers("origin", 3), (std::vector<double>{10, 10, 0}));
  EXPECT_DOUBLE_EQ(f.map("goal").number("radius"), 0.1);
  EXPECT_EQ(f.map("goal").numbers("center", 3)[0], 19.5);
  EXPECT_DOUBLE_EQ(f.map("spawn").number("margin"), 0.3);
  wh::io::Fields hf = f.map("geometry").map("heightfield");
  EXPECT_EQ(hf.integer("nx"), 101);
  // Heights travel as float32 to keep a 10 x 20 grid near 10 MB.
  const msgpack::object& h = hf.get("heights");
  ASSERT_EQ(h.type, msgpack::type::ARRAY);
  EXPECT_EQ(h.via.array.ptr[500].type, msgpack::type::FLOAT32);
}

TEST(TerrainRecord, BadRecordsNameTheRecordAndField) {
  TerrainSet set = generate_grid(grid_of(Type::Slope, Direction::Up, 1, 1), shipped_levels());
  TerrainSet stairs = generate_grid(grid_of(Type::Stairs, Direction::Up, 1, 1), shipped_levels());
  const Piece& p = set.pieces[0];
  struct Case {
    const char* what;
    const Piece* piece;
    std::function<void(msgpack::object&, msgpack::zone&)> edit;
    const char* expect;
  };
  std::vector<Case> cases = {
      {"unknown type", &p, [](auto& o, auto& z) { *field(o, "type") = msgpack::object("hill", z); }, "field 'type'"},
      {"missing goal", &p, [](auto& o, auto&) { drop(o, "goal"); }, "field 'goal'"},
      {"bad kind", &p, [](auto& o, auto& z) { *field(o, "kind") = msgpack::object("tiles", z); }, "field 'kind'"},
      {"flat with a direction", &p, [](auto& o, auto& z) { *field(o, "type") = msgpack::object("flat", z); }, "field 'direction'"},
      {"nan origin", &p, [](auto& o, auto&) { field(o, "origin")->via.array.ptr[1] = msgpack::object(std::nan("")); }, "field 'origin'"},
      {"min above max", &p, [](auto& o, auto&) { field(o, "max")->via.array.ptr[0] = msgpack::object(-1.0); }, "field 'max'"},
      {"zero goal radius", &p, [](auto& o, auto&) { *field(*field(o, "goal"), "radius") = msgpack::object(0.0); }, "goal: field 'radius'"},
      {"nx * ny != heights", &p,
       [](auto& o, auto&) { *field(*field(*field(o, "geometry"), "heightfield"), "nx") = msgpack::object(100); }, "field 'heights'"},
      {"negative cell", &p,
       [](auto& o, auto&) { *field(*field(*field(o, "geometry"), "heightfield"), "cell") = msgpack::object(-0.1); }, "field 'cell'"},
      {"nan height", &p,
       [](auto& o, auto&) {
         field(*field(*field(o, "geometry"), "heightfield"), "heights")->via.array.ptr[7] = msgpack::object(std::nan(""));
       },
       "field 'heights'"},
      {"no geometry at all", &p, [](auto& o, auto&) { drop(*field(o, "geometry"), "heightfield"); }, "at least one box"},
      {"slope without its angle", &p, [](auto& o, auto&) { drop(o, "slope_deg"); }, "field 'slope_deg'"},
      {"zero box size", &stairs.pieces[0],
       [](auto& o, auto&) { field(*field(o, "geometry"), "boxes")->via.array.ptr[2].via.array.ptr[4] = msgpack::object(0.0); },
       "box 2"},
      {"short box", &stairs.pieces[0],
       [](auto& o, auto&) { field(*field(o, "geometry"), "boxes")->via.array.ptr[1].via.array.size = 5; }, "6 numbers"},
      {"negative step height", &stairs.pieces[0], [](auto& o, auto&) { *field(o, "step_height") = msgpack::object(-0.01); },
       "field 'step_height'"},
      {"margin too wide", &p, [](auto& o, auto&) { *field(*field(o, "spawn"), "margin") = msgpack::object(5.0); },
       "spawn: field 'margin'"},
  };
  for (const Case& c : cases) {
    std::string msg = error_after(*c.piece, c.edit);
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.what << ": " << msg;
    EXPECT_EQ(msg.rfind("in.mp: byte 1234", 0), 0u) << c.what << ": names the record: " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << c.what;
  }
  EXPECT_EQ(error_after(p, [](auto&, auto&) {}), "") << "the unedited record is valid";
}
