// wheely.trajectory records (what the simulator knows each control step) and action input for driving it:
// a wheely.actions or wheely.trajectory stream, msgpack or JSON Lines, read one record at a time (pipe lockstep).
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <msgpack.hpp>

#include "io/record.hpp"
#include "io/stream.hpp"
#include "sim/world.hpp"

namespace wh::sim {

inline constexpr const char* kTrajectoryFormat = "wheely.trajectory";
inline constexpr int kTrajectoryMajor = 1;
inline constexpr int kTrajectoryMinor = 0;
inline constexpr const char* kActionsFormat = "wheely.actions";
inline constexpr int kActionsMajor = 1;

// Per-step labels that are not physics: where the robot is.
struct StepLabels {
  int episode = 0;
  const char* terrain = "flat";  // type of the piece under the base
  int level = 1;
  int tile = 0;
};

// Header fields of a trajectory stream describing the robot and the simulator settings.
io::Map trajectory_header(const World& world);
// One step record. `action` (action_size values) is the action applied in the step that led here, or nullptr.
io::Map state_record(const World& world, const StepLabels& labels, const double* action);

// A JSON text (one value) as msgpack bytes; throws Error naming `where` on malformed JSON.
std::string json_to_msgpack(const std::string& text, const std::string& where);

// Reads action records from a file or stdin ("-"). The format is detected from the first byte: '{' starts
// JSON Lines, anything else msgpack. The first object must be a wheely.actions or wheely.trajectory header.
class ActionInput {
 public:
  explicit ActionInput(const std::string& path);
  ~ActionInput();
  ActionInput(const ActionInput&) = delete;
  ActionInput& operator=(const ActionInput&) = delete;

  const std::string& format() const { return format_; }
  // The next record, or nullptr at the end of the input. Valid until the next call.
  const io::Fields* next();
  // Where the last record came from, for messages: "<stdin>: line 3" or "actions.mp: byte 118: record 2".
  std::string where() const;
  // The record's "action": exactly n finite numbers (throws Error naming the record otherwise).
  void action(const io::Fields& record, size_t n, double* out) const;

 private:
  bool read_more();
  bool next_object(msgpack::object_handle& out);

  std::string name_;
  int fd_ = -1;
  bool owns_fd_ = false;
  bool json_ = false;
  bool eof_ = false;
  std::string buffer_;  // JSON: unread text
  size_t line_ = 0;
  uint64_t record_ = 0;
  uint64_t fed_ = 0;            // msgpack: bytes handed to the unpacker so far
  uint64_t next_start_ = 0;     // msgpack: offset where the next record begins
  uint64_t record_offset_ = 0;  // msgpack: offset of the record last returned
  msgpack::unpacker unpacker_;
  msgpack::object_handle handle_;
  std::optional<io::Fields> current_;
  std::string format_;
};

// Writes records as they come, to a file (atomically, on commit) or to stdout, where every record is flushed
// at once so that a driver reading our output in lockstep never waits.
class RecordSink {
 public:
  RecordSink(const std::string& path, bool json, bool lockstep);
  void write(const io::Map& record);
  void commit();

 private:
  bool lockstep_;
  bool json_;
  std::unique_ptr<io::Writer> writer_;
  std::string line_;
};

}  // namespace wh::sim
