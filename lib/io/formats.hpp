// The names of the stream formats that more than one part of the library writes or reads, each defined once, and
// the versions from which each stream format ends with its end record.
#pragma once
#include <string_view>

namespace wh::io {

inline constexpr const char* kTrajectoryFormat = "wheely.trajectory";
inline constexpr const char* kActionsFormat = "wheely.actions";
inline constexpr const char* kObservationsFormat = "wheely.observations";
inline constexpr const char* kPolicyFormat = "wheely.policy";
inline constexpr const char* kGateFormat = "wheely.gate";
inline constexpr const char* kCheckpointFormat = "wheely.checkpoint";
inline constexpr const char* kTrainLogFormat = "wheely.trainlog";
inline constexpr const char* kRolloutFormat = "wheely.rollout";
inline constexpr const char* kTerrainFormat = "wheely.terrain";

inline constexpr int kTrainLogMinor = 1;  // wheely.trainlog 1.1: ends with the end record
// A training log record's wall-clock fields: runs of the same settings differ in them alone, so the checksum a
// checkpoint records of its log (log_checksum) leaves them out.
inline constexpr std::string_view kTrainLogClockKeys[] = {"samples_per_second", "time_physics", "time_inference",
                                                          "time_learning", "time_total", "time_communication"};

// The end record, the last object of every stream the Writer writes: {"end_of_stream": true, "records": N}, N the
// records between the header and it. A stream cut at a record boundary is told from a whole one by its absence.
inline constexpr const char* kEndOfStreamKey = "end_of_stream";
inline constexpr const char* kEndRecordsKey = "records";

// The first minor version of major 1 of a stream format from which its streams end with the end record, so that
// a reader requires it there (older streams are read as before); -1 for the formats that are no stream of
// records (single-object files) or that these programs do not write.
constexpr int end_record_minor(std::string_view format) {
  if (format == kTerrainFormat) return 2;
  if (format == kTrajectoryFormat) return 1;
  if (format == kActionsFormat) return 2;  // 1.1: a controller's header keys, without the end record
  if (format == kRolloutFormat) return 3;
  if (format == kTrainLogFormat) return 1;
  return -1;
}

// Whether a stream of this format and version ends with the end record (so a reader requires it).
constexpr bool ends_with_end_record(std::string_view format, int major, int minor) {
  const int from = end_record_minor(format);
  return from >= 0 && (major > 1 || (major == 1 && minor >= from));
}

// Whether a stream of this format that requires the end record is still read, with a note, to its last whole
// record when the record is missing: training logs only, which are written in place record by record so that a
// killed run keeps what it finished, and are read while their run goes on.
constexpr bool end_record_may_be_missing(std::string_view format) { return format == kTrainLogFormat; }

}  // namespace wh::io
