// msgpack streams: a header map, then records, then the end record. Constant-memory reading and atomic,
// pipe-friendly writing.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <msgpack.hpp>

#include "io/formats.hpp"
#include "io/input_file.hpp"
#include "io/json.hpp"
#include "io/output_file.hpp"
#include "io/record.hpp"

namespace wh::io {

// What a stream header says about itself; every program fills one in.
struct StreamHeader {
  std::string format;    // e.g. "wheely.terrain"
  int version_major = 1;
  int version_minor = 0;
  std::string producer;  // "terrain-gen 0.1.0"
  Map args;              // the arguments the producer ran with
  Map extra;             // format-specific header fields, merged in after the standard ones
};

// The header fields as a map: format, version "M.m", producer, args, then the extra fields.
Map header_map(const StreamHeader& h);

struct WriterOptions {
  bool json = false;            // JSON Lines instead of msgpack
  bool allow_terminal = false;  // tests only: permit binary to a terminal
  // Logs of long runs: one whole record per write(2), into a temporary file beside the log until publish() puts
  // it in place (the old log is kept until then), then straight into the log, so a killed run keeps every record
  // it finished; on stdout, every record goes out at once (lockstep pipes: the reader never waits).
  // resume_at >= 0 continues an existing log from that many bytes (a checkpoint's): they are copied into the
  // temporary file, and the old log is left whole until publish().
  bool direct = false;
  long long resume_at = -1;
  uint64_t resume_records = 0;  // the records in those bytes (the checkpoint's iterations), which the end record counts
  // Keep log_checksum() over the objects written, starting from this value (0, or a resumed log's first bytes'
  // checksum); none kept without it.
  std::optional<uint32_t> checksum = std::nullopt;
};

// Writes a stream to a file or stdout ("-") through an OutputFile (atomically onto regular files); direct logs
// are written in place. A stream (begun by write_header, or a resumed log) ends with the end record at commit.
class Writer {
 public:
  Writer(const std::string& path, WriterOptions options = {});
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  void write_header(const StreamHeader& h);
  void write(const Map& record);
  // Write the end record (streams), flush everything; for files, fsync and rename into place. Without commit a file
  // output is discarded, and a stream on stdout is left without its end record: its reader sees it was cut.
  void commit();
  // Flush and put the file in place now, then go on writing it there (direct logs at a checkpoint).
  void publish();
  const std::string& path() const { return path_; }
  // Bytes of the stream written so far (resumed direct logs: counting the part copied from the old log).
  long long bytes_written() const { return written_; }
  // log_checksum() over the objects written so far (with options.checksum): a checkpoint records it, and a resumed
  // run's log must give the same.
  std::optional<uint32_t> checksum() const { return options_.checksum; }

 private:
  void put(const Map& object);  // write one object, counted or not
  void write_packed(const char* data, size_t size);
  void flush_buffer();

  std::string path_;
  WriterOptions options_;
  std::unique_ptr<OutputFile> out_;
  bool committed_ = false;
  bool stream_ = false;    // a header was written: commit ends the stream with the end record
  uint64_t records_ = 0;   // records after the header so far
  long long written_ = 0;
  msgpack::sbuffer buffer_;
  std::string json_line_;
};

// Hard limits that keep a hostile or corrupt stream from costing unbounded memory.
struct ReaderLimits {
  size_t max_array = 1u << 24;
  size_t max_map = 1u << 20;
  size_t max_str = 1u << 24;
  size_t max_bin = 1u << 28;
  size_t max_ext = 1u << 20;
  size_t max_depth = 32;
  size_t max_record_bytes = size_t(1) << 28;
  uint64_t end = UINT64_MAX;  // read no byte at or past this offset: the stream is a file's first `end` bytes
                              // (which need not hold its end record)
};

// Reads a stream from a file or stdin ("-"); checks the header's format and major version. The end record ends
// the stream (its count checked, nothing after it); a stream whose version has one and ends without it is an Error
// saying it was cut, but for training logs, read to their last whole record (cut() then says so).
class Reader {
 public:
  // expected_format empty: accept any wheely.* format (the caller checks format()).
  Reader(const std::string& path, const std::string& expected_format, int supported_major, ReaderLimits limits = {});
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  const Fields& header() const { return *header_; }
  const std::string& format() const { return format_; }
  int version_major() const { return major_; }
  int version_minor() const { return minor_; }
  // The next record, or nullptr at the end of the stream (its end record, or the end of a stream without one).
  // Valid until the next call.
  const Fields* next();
  // True once a training log has ended without its end record (a killed or a running run): cut_note() says so.
  bool cut() const { return cut_; }
  std::string cut_note() const;
  // Byte offset of the record last returned.
  uint64_t record_offset() const { return record_offset_; }
  const std::string& name() const { return name_; }

  // Construct from an in-memory buffer (tests and the fuzzer).
  static std::unique_ptr<Reader> from_memory(const std::string& bytes, const std::string& name,
                                             const std::string& expected_format, int supported_major,
                                             ReaderLimits limits = {});

 private:
  Reader(std::string name, ReaderLimits limits);
  void open_header(const std::string& expected_format, int supported_major);
  bool next_object();  // fills handle_; false at clean EOF
  size_t fill();       // read more input into the unpacker; returns bytes read
  bool at_end();       // no byte follows the last object
  void end_without_end_record();  // the stream ended without its end record: fails unless that is allowed
  [[noreturn]] void fail(uint64_t offset, const std::string& what) const;
  std::string format_display() const;

  std::string name_;
  ReaderLimits limits_;
  std::unique_ptr<InputFile> input_;  // null when reading from memory
  const std::string* memory_ = nullptr;
  std::string memory_copy_;
  size_t memory_pos_ = 0;
  bool eof_ = false;
  msgpack::unpacker unpacker_;
  msgpack::object_handle handle_;
  std::optional<Fields> header_;
  std::optional<Fields> current_;
  std::string format_;
  int major_ = 0, minor_ = 0;
  uint64_t record_offset_ = 0;
  uint64_t record_index_ = 0;  // records returned so far
  bool done_ = false;          // the end was reached
  bool cut_ = false;
  uint64_t fed_ = 0;         // bytes handed to the unpacker so far
  uint64_t next_start_ = 0;  // offset where the next object begins
  msgpack::object_handle header_handle_;
};

// The end record's checks, for every reader of records: `end' must say end_of_stream true and count `records',
// the records before it (Error naming the field otherwise).
void check_end_record(const Fields& end, uint64_t records);
// What a reader says of a stream of this format and version that ends after `records' records without its end
// record: it was cut.
std::string cut_text(const std::string& format, int major, int minor, uint64_t records);

// The CRC-32 (zlib's) over one more object of a training log after those `crc` covers: its JSON text without the
// wall-clock fields (kTrainLogClockKeys), read back and written again, so that every run of the same settings, in
// either form (msgpack or JSON Lines), gives the same.
uint32_t log_checksum(uint32_t crc, const msgpack::object& object);

// Before a run resumed from `checkpoint` continues the training log `log` (JSON Lines when json): the log's first
// bytes, as many as the checkpoint records, must be a whole wheely.trainlog in that form with one record for each
// iteration up to the checkpoint's and, where the checkpoint records their checksum (`log_crc32`), those very
// objects, or Error says what differs (a checkpoint whose run wrote no log: BadValue). Returns the checksum of
// those objects; nothing for a checkpoint that is not a regular file (left to the run to read: it can be read
// only once) or that records no log's length.
std::optional<uint32_t> check_log_to_resume(const std::string& log, bool json, const std::string& checkpoint);

// Single-object files (policies, selectors, checkpoints): one map carrying the header keys too.
void write_object_file(const std::string& path, const StreamHeader& h, const Map& body, WriterOptions options = {});
// That one map: the header's fields, then the body's (a file embedded in another is its bytes()).
Map object_map(const StreamHeader& h, const Map& body);

}  // namespace wh::io
