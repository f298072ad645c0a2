// msgpack streams: writing a header and records atomically, reading them back in constant memory.
#include "io/stream.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "core/text.hpp"
#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "io/formats.hpp"
#include "io/output_file.hpp"

namespace wh::io {

namespace {

constexpr size_t kFlushBytes = 1 << 20;
constexpr size_t kReadChunk = 1 << 16;

std::string errno_text() { return std::strerror(errno); }

}  // namespace

uint32_t log_checksum(uint32_t crc, const msgpack::object& object) {
  std::string text;
  if (object.type == msgpack::type::MAP) {
    // A map of the same entries less the wall-clock ones (the zone holds no copy of their values).
    msgpack::zone zone;
    msgpack::object kept = object;
    kept.via.map.ptr = static_cast<msgpack::object_kv*>(
        zone.allocate_align(sizeof(msgpack::object_kv) * std::max<uint32_t>(object.via.map.size, 1)));
    kept.via.map.size = 0;
    for (uint32_t i = 0; i < object.via.map.size; ++i) {
      const msgpack::object& key = object.via.map.ptr[i].key;
      const bool clock = key.type == msgpack::type::STR &&
                         std::find(std::begin(kTrainLogClockKeys), std::end(kTrainLogClockKeys),
                                   std::string_view(key.via.str.ptr, key.via.str.size)) != std::end(kTrainLogClockKeys);
      if (!clock) kept.via.map.ptr[kept.via.map.size++] = object.via.map.ptr[i];
    }
    to_json(kept, text);
  } else {
    to_json(object, text);
  }
  // Read back and written again: a JSON Lines log's objects are the text read back, and a number may print
  // otherwise once read (a float32's 9 digits are 17 as the float64 read back).
  const std::string packed = json_to_msgpack(text, "checksum");
  const msgpack::object_handle again = msgpack::unpack(packed.data(), packed.size());
  text.clear();
  to_json(again.get(), text);
  return static_cast<uint32_t>(::crc32_z(crc, reinterpret_cast<const Bytef*>(text.data()), text.size()));
}

Map header_map(const StreamHeader& h) {
  Map m;
  m.put("format", h.format);
  m.put("version", std::to_string(h.version_major) + "." + std::to_string(h.version_minor));
  m.put("producer", h.producer);
  m.put("args", h.args);
  // Extra fields follow; they are merged by re-packing the extra map's entries.
  msgpack::sbuffer buf;
  h.extra.pack_into(buf);
  msgpack::object_handle oh = msgpack::unpack(buf.data(), buf.size());
  const auto& em = oh.get().via.map;
  for (uint32_t i = 0; i < em.size; ++i) {
    const auto& k = em.ptr[i].key;
    m.put(std::string_view(k.via.str.ptr, k.via.str.size), em.ptr[i].val);
  }
  return m;
}

// ---------------------------------------------------------------- Writer

Writer::Writer(const std::string& path, WriterOptions options) : path_(path), options_(options) {
  if (path_ == "-" || path_.empty()) {
    path_ = "-";
    if (!options_.json && !options_.allow_terminal && ::isatty(STDOUT_FILENO))
      throw BadValue("output", "-", "refusing to write a binary msgpack stream to a terminal: name a FILE, use a pipe, "
                                    "or " + BadValue::ref("json"));
  }
  if (!options_.direct || path_ == "-" || options_.resume_at < 0) {
    out_ = std::make_unique<OutputFile>(path_);
    return;
  }
  stream_ = true;  // its header is in the part copied
  records_ = options_.resume_records;
  // A resumed log must already be there: it is copied up to the checkpoint into the new log's temporary file, so
  // the old one stays whole until the resumed run first publishes.
  std::ifstream old(path_, std::ios::binary);
  if (!old && errno == ENOENT) throw Error(path_ + ": not found: expected the log of the run being resumed");
  if (!old) throw Error(path_ + ": cannot read the log being resumed: " + errno_text());
  out_ = std::make_unique<OutputFile>(path_);
  std::string chunk(size_t{1} << 20, '\0');
  while (written_ < options_.resume_at) {
    const long long want = std::min<long long>(static_cast<long long>(chunk.size()), options_.resume_at - written_);
    old.read(chunk.data(), want);
    if (old.gcount() != want)
      throw Error(path_ + ": shorter than the " + std::to_string(options_.resume_at) +
                  " bytes the checkpoint recorded: expected the log of the run being resumed");
    out_->write(chunk.data(), static_cast<size_t>(want));
    written_ += want;
  }
}

Writer::~Writer() = default;

void Writer::flush_buffer() {
  if (buffer_.size() == 0) return;
  out_->write(buffer_.data(), buffer_.size());
  written_ += static_cast<long long>(buffer_.size());
  buffer_.clear();
}

void Writer::write_packed(const char* data, size_t size) {
  if (options_.json) {
    msgpack::object_handle oh = msgpack::unpack(data, size);
    json_line_.clear();
    to_json(oh.get(), json_line_);
    json_line_.push_back('\n');
    buffer_.write(json_line_.data(), json_line_.size());
  } else {
    buffer_.write(data, size);
  }
  if (buffer_.size() >= kFlushBytes || options_.direct) flush_buffer();
}

void Writer::write_header(const StreamHeader& h) {
  if (end_record_minor(h.format) >= 0 && !ends_with_end_record(h.format, h.version_major, h.version_minor))
    throw Error(path_ + ": " + h.format + " " + std::to_string(h.version_major) + "." + std::to_string(h.version_minor) +
                ": a stream written now is version 1." + std::to_string(end_record_minor(h.format)) +
                " or later (it ends with the end record)");
  put(header_map(h));
  stream_ = true;
  records_ = 0;
}

void Writer::write(const Map& record) {
  put(record);
  if (stream_) ++records_;
}

void Writer::put(const Map& record) {
  if (committed_) throw Error(path_ + ": write after commit");
  if (options_.checksum) {
    const std::string bytes = record.bytes();
    const msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
    options_.checksum = log_checksum(*options_.checksum, oh.get());
  }
  if (options_.json) {
    std::string bytes = record.bytes();
    write_packed(bytes.data(), bytes.size());
  } else {
    record.pack_into(buffer_);
    if (buffer_.size() >= kFlushBytes || options_.direct) flush_buffer();
  }
}

void Writer::commit() {
  if (committed_) return;
  if (stream_) put(Map().put(kEndOfStreamKey, true).put(kEndRecordsKey, records_));
  flush_buffer();
  out_->commit();
  committed_ = true;
}

void Writer::publish() {
  if (committed_) return;
  flush_buffer();
  out_->publish();
}

std::optional<uint32_t> check_log_to_resume(const std::string& log, bool json, const std::string& checkpoint) {
  struct stat st;
  if (::stat(checkpoint.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
  long long bytes = 0, iteration = 0, crc = -1;  // crc -1: a checkpoint written before it was recorded
  {
    Reader ck(checkpoint, kCheckpointFormat, 1);
    if (!ck.header().has("log_bytes") || !ck.header().has("iteration")) return std::nullopt;  // the run says why
    bytes = ck.header().integer("log_bytes");
    iteration = ck.header().integer("iteration");
    if (ck.header().has("log_crc32")) crc = ck.header().integer("log_crc32");
  }
  if (bytes <= 0)
    throw BadValue("log", log, "the run being resumed wrote no log (" + checkpoint + " records none): resume without it");
  const std::string whose = ": expected the log of the run being resumed";
  if (log == "-") throw BadValue("log", log, "a resumed log is continued in its file: give the file the run wrote");
  std::ifstream in(log, std::ios::binary);
  if (!in && errno == ENOENT) throw Error(log + ": not found" + whose);
  if (!in || ::stat(log.c_str(), &st) != 0) throw Error(log + ": cannot read the log being resumed: " + errno_text());
  if (!S_ISREG(st.st_mode)) throw Error(log + ": not a regular file" + whose);
  if (st.st_size < bytes)
    throw Error(log + ": shorter than the " + std::to_string(bytes) + " bytes the checkpoint recorded" + whose);
  const bool json_log = in.peek() == '{';
  if (json_log != json)
    throw Error(log + (json_log ? ": JSON Lines, and this run writes msgpack: resume with --json, as the run was started"
                                : ": not JSON Lines, and this run writes them (--json): resume as the run was started"));
  // Each record must be the next iteration, and the checkpoint's bytes must end at the record of its iteration.
  long long records = 0;
  uint32_t have = 0;  // the checksum of the objects so far
  auto check_record = [&](const Fields& r, bool header) {
    have = log_checksum(have, r.object());
    if (header) {
      const std::string format = r.string("format");
      if (format != kTrainLogFormat) r.fail("format", std::string("'") + kTrainLogFormat + "', got '" + shown(format) + "'");
      return;
    }
    ++records;
    if (r.integer("iteration") != records)
      r.fail("iteration", std::to_string(records) + ", the next (not the log of the run being resumed), got " +
                              std::to_string(r.integer("iteration")));
  };
  if (json) {
    std::string line;
    long long at = 0, number = 0;
    while (at < bytes && std::getline(in, line)) {
      ++number;
      at += static_cast<long long>(line.size()) + 1;
      if (at > bytes || in.eof())
        throw Error(log + ": line " + std::to_string(number) + ": goes past the " + std::to_string(bytes) +
                    " bytes the checkpoint recorded" + whose);
      const std::string where = log + ": line " + std::to_string(number);
      const std::string packed = json_to_msgpack(line, where);
      msgpack::object_handle h = msgpack::unpack(packed.data(), packed.size());
      if (h.get().type != msgpack::type::MAP) throw Error(where + ": expected a " + std::string(kTrainLogFormat) + " record");
      const Fields record(h.get(), where);
      if (number > 1 && record.has(kEndOfStreamKey)) {  // the Reader's rule: the end record ends the log
        check_end_record(record, static_cast<uint64_t>(records));
        break;
      }
      check_record(record, number == 1);
    }
  } else {
    ReaderLimits prefix;
    prefix.end = static_cast<uint64_t>(bytes);
    Reader r(log, kTrainLogFormat, 1, prefix);
    have = log_checksum(have, r.header().object());
    while (const Fields* f = r.next()) check_record(*f, false);
  }
  if (records != iteration)
    throw Error(log + ": its first " + std::to_string(bytes) + " bytes hold " + std::to_string(records) +
                " iterations, and the checkpoint is at iteration " + std::to_string(iteration) + whose);
  // Shaped right is not yet the run's own: a number changed inside a record, or another run's header, reads as well.
  if (crc >= 0 && have != static_cast<uint64_t>(crc))
    throw Error(log + ": not this run's log up to its checkpoint (the checksum of its header and first " +
                std::to_string(records) + " records differs from the one " + checkpoint + " records)" + whose);
  return have;
}

void write_object_file(const std::string& path, const StreamHeader& h, const Map& body, WriterOptions options) {
  Writer w(path, options);
  w.write(object_map(h, body));
  w.commit();
}

Map object_map(const StreamHeader& h, const Map& body) {
  Map m = header_map(h);
  msgpack::sbuffer buf;
  body.pack_into(buf);
  msgpack::object_handle oh = msgpack::unpack(buf.data(), buf.size());
  const auto& bm = oh.get().via.map;
  for (uint32_t i = 0; i < bm.size; ++i) {
    const auto& k = bm.ptr[i].key;
    m.put(std::string_view(k.via.str.ptr, k.via.str.size), bm.ptr[i].val);
  }
  return m;
}

// ---------------------------------------------------------------- Reader

namespace {
msgpack::unpack_limit to_unpack_limit(const ReaderLimits& l) {
  return msgpack::unpack_limit(l.max_array, l.max_map, l.max_str, l.max_bin, l.max_ext, l.max_depth);
}
}  // namespace

Reader::Reader(std::string name, ReaderLimits limits)
    : name_(std::move(name)), limits_(limits), unpacker_(nullptr, nullptr, kReadChunk, to_unpack_limit(limits)) {}

Reader::Reader(const std::string& path, const std::string& expected_format, int supported_major, ReaderLimits limits)
    : Reader(display_name(path), limits) {
  input_ = std::make_unique<InputFile>(path, "a stream file");
  open_header(expected_format, supported_major);
}

std::unique_ptr<Reader> Reader::from_memory(const std::string& bytes, const std::string& name,
                                            const std::string& expected_format, int supported_major,
                                            ReaderLimits limits) {
  std::unique_ptr<Reader> r(new Reader(name, limits));
  r->memory_copy_ = bytes;
  r->memory_ = &r->memory_copy_;
  r->open_header(expected_format, supported_major);
  return r;
}

Reader::~Reader() = default;

void Reader::fail(uint64_t offset, const std::string& what) const {
  throw Error(name_ + ": byte " + std::to_string(offset) + ": " + what);
}

size_t Reader::fill() {
  if (eof_) return 0;
  unpacker_.reserve_buffer(kReadChunk);
  const size_t want = static_cast<size_t>(std::min<uint64_t>(kReadChunk, limits_.end - std::min(fed_, limits_.end)));
  size_t n = 0;
  if (want == 0) {
  } else if (memory_) {
    n = std::min(want, memory_->size() - memory_pos_);
    std::memcpy(unpacker_.buffer(), memory_->data() + memory_pos_, n);
    memory_pos_ += n;
  } else {
    n = input_->read(unpacker_.buffer(), want);
  }
  if (n == 0) eof_ = true;
  unpacker_.buffer_consumed(n);
  fed_ += n;
  return n;
}

bool Reader::next_object() {
  for (;;) {
    uint64_t start = next_start_;
    try {
      if (unpacker_.next(handle_)) {
        record_offset_ = start;
        next_start_ = fed_ - unpacker_.nonparsed_size();
        return true;
      }
    } catch (const msgpack::depth_size_overflow&) {
      fail(start, "nesting deeper than " + std::to_string(limits_.max_depth) + ": expected a record");
    } catch (const msgpack::size_overflow& e) {
      fail(start, std::string("length field out of range (") + e.what() + "): expected a " + format_display() + " record");
    } catch (const msgpack::parse_error&) {
      fail(start, "not msgpack data: expected a " + format_display() + " record");
    } catch (const msgpack::unpack_error& e) {
      fail(start, std::string("malformed msgpack (") + e.what() + ")");
    }
    if (fed_ - start > limits_.max_record_bytes)
      fail(start, "record longer than " + std::to_string(limits_.max_record_bytes) + " bytes");
    if (fill() == 0) {
      if (fed_ > start)
        fail(start, "truncated record (" + std::to_string(fed_ - start) + " bytes, then the stream ends)");
      return false;
    }
  }
}

std::string Reader::format_display() const { return format_.empty() ? std::string("wheely") : format_; }

void Reader::open_header(const std::string& expected_format, int supported_major) {
  if (!next_object()) {
    fail(0, "empty input: expected a " + (expected_format.empty() ? std::string("wheely") : expected_format) +
                " stream header");
  }
  header_handle_ = std::move(handle_);
  const msgpack::object& h = header_handle_.get();
  std::string want = expected_format.empty() ? std::string("a wheely.* stream") : "'" + expected_format + "'";
  if (h.type != msgpack::type::MAP) fail(0, "expected a stream header map (format " + want + ")");
  header_.emplace(h, name_ + ": header");
  const msgpack::object* f = header_->find("format");
  if (!f || f->type != msgpack::type::STR) fail(0, "header has no 'format' string: expected format " + want);
  format_.assign(f->via.str.ptr, f->via.str.size);
  if (!expected_format.empty() && format_ != expected_format)
    fail(0, "format is '" + shown(format_) + "', expected " + want);
  if (expected_format.empty() && format_.rfind("wheely.", 0) != 0)
    fail(0, "format is '" + shown(format_) + "', expected " + want);
  const msgpack::object* v = header_->find("version");
  if (!v || v->type != msgpack::type::STR) fail(0, "header has no 'version' string: expected \"MAJOR.MINOR\"");
  std::string vs(v->via.str.ptr, v->via.str.size);
  if (std::sscanf(vs.c_str(), "%d.%d", &major_, &minor_) != 2 || major_ < 0 || minor_ < 0)
    fail(0, "version '" + shown(vs) + "' is not \"MAJOR.MINOR\"");
  if (major_ > supported_major)
    fail(0, format_ + " version " + vs + " is newer than this program reads (major " + std::to_string(supported_major) +
                ")");
}

const Fields* Reader::next() {
  if (done_ || !next_object()) {
    if (!done_) end_without_end_record();
    done_ = true;
    current_.reset();
    return nullptr;
  }
  const msgpack::object& o = handle_.get();
  if (o.type != msgpack::type::MAP) fail(record_offset_, "expected a " + format_ + " record (a map)");
  for (uint32_t i = 0; i < o.via.map.size; ++i)
    if (o.via.map.ptr[i].key.type != msgpack::type::STR)
      fail(record_offset_, "expected a " + format_ + " record with string keys");
  current_.emplace(o, name_ + ": byte " + std::to_string(record_offset_));
  if (current_->has(kEndOfStreamKey)) {
    check_end_record(*current_, record_index_);
    if (!at_end()) fail(next_start_, "data after the end record: expected the stream to end there");
    done_ = true;
    current_.reset();
    return nullptr;
  }
  ++record_index_;
  return &*current_;
}

bool Reader::at_end() {
  while (fed_ == next_start_)
    if (fill() == 0) return true;
  return false;
}

void Reader::end_without_end_record() {
  // A file's first bytes (a log up to its checkpoint) end where they were cut; older versions have no end record.
  if (limits_.end != UINT64_MAX || !ends_with_end_record(format_, major_, minor_)) return;
  if (end_record_may_be_missing(format_)) {
    cut_ = true;
    return;
  }
  fail(next_start_, cut_text(format_, major_, minor_, record_index_));
}

std::string Reader::cut_note() const {
  return name_ + ": note: no end record after " + std::to_string(record_index_) +
         " records: its run was stopped before it finished, or is still going; read to its last whole record";
}

void check_end_record(const Fields& end, uint64_t records) {
  if (!end.boolean(kEndOfStreamKey)) end.fail(kEndOfStreamKey, "true (the end record)");
  const msgpack::object& n = end.get(kEndRecordsKey);
  if (n.type != msgpack::type::POSITIVE_INTEGER || n.via.u64 != records)
    end.fail(kEndRecordsKey, "the count of the records before the end record, " + std::to_string(records) +
                                 " (records are missing or were added)");
}

std::string cut_text(const std::string& format, int major, int minor, uint64_t records) {
  return "the stream was cut: it ends after " + std::to_string(records) + " records without its end record (every " +
         format + " " + std::to_string(major) + "." + std::to_string(minor) +
         " stream ends with one: the program writing it did not finish)";
}

}  // namespace wh::io
