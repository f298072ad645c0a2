// Lockstep input: a stream read one record at a time, msgpack or JSON Lines, never waiting for more than the
// record asked for, so two programs can step each other through pipes. The simulator reads its actions with it
// (wheely-sim replay and pipe: wheely.actions or wheely.trajectory), a controller outside the simulator its
// observations (rollout and moe-run --obs-in: wheely.observations or wheely-sim's wheely.trajectory).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <msgpack.hpp>

#include "io/formats.hpp"
#include "io/input_file.hpp"
#include "io/record.hpp"

namespace wh::io {

inline constexpr int kActionsMajor = 1;

// Reads records from a file or stdin ("-"). The format is detected from the first byte: '{' starts JSON Lines,
// anything else msgpack. The first object must be the header of one of `formats` (major version 1). The end record
// ends the input (nothing may follow it); a version that has one must end with it (Error: the stream was cut).
class ActionInput {
 public:
  explicit ActionInput(const std::string& path,
                       std::vector<std::string> formats = {kActionsFormat, kTrajectoryFormat});
  ActionInput(const ActionInput&) = delete;
  ActionInput& operator=(const ActionInput&) = delete;

  const std::string& format() const { return format_; }
  // The stream's header.
  const io::Fields& header() const { return *header_; }
  // The next record, or nullptr at the end of the input (its end record). Valid until the next call.
  const io::Fields* next();
  // Where the last record came from, for messages: "<stdin>: line 3" or "actions.mp: byte 118: record 2".
  std::string where() const;
  // The record's "action": exactly n finite numbers (throws Error naming the record otherwise).
  void action(const io::Fields& record, size_t n, double* out) const;
  // Whether the input ends, with its end record where its version has one and no other record, within timeout_ms
  // milliseconds (a lockstep peer that stopped reading us after its last record has also closed what we read).
  // Reads what comes: a record that comes instead is lost (the caller stops), and a stream cut is an Error.
  bool ends_within(int timeout_ms);

 private:
  bool read_more();
  bool next_object(msgpack::object_handle& out);
  void feed_unpacker(const char* data, size_t size);
  const io::Fields* next_map();  // the next object, which must be a map with string keys; nullptr at the input's end
  std::string position(uint64_t record) const;  // where() for the record numbered `record'

  std::string name_;
  InputFile input_;
  bool json_ = false;
  bool eof_ = false;
  bool done_ = false;  // the end record, or the end of the input, was reached
  int major_ = 0, minor_ = 0;
  std::string buffer_;  // JSON: unread text
  size_t line_ = 0;
  uint64_t record_ = 0;
  uint64_t fed_ = 0;            // msgpack: bytes handed to the unpacker so far
  uint64_t next_start_ = 0;     // msgpack: offset where the next record begins
  uint64_t record_offset_ = 0;  // msgpack: offset of the record last returned
  msgpack::unpacker unpacker_;
  msgpack::object_handle handle_;
  msgpack::object_handle header_handle_;
  std::optional<io::Fields> header_;
  std::optional<io::Fields> current_;
  std::string format_;
};

}  // namespace wh::io
