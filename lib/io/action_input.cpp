// The lockstep stream reader (actions for the simulator, observations for a controller outside it): msgpack or
// JSON Lines told apart by the first byte, one record at a time.
#include "io/action_input.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/text.hpp"
#include "core/error.hpp"
#include "io/json.hpp"
#include "io/stream.hpp"

namespace wh::io {

namespace {

// "'wheely.actions' or 'wheely.trajectory'": the formats a reader takes, for messages.
std::string format_list(const std::vector<std::string>& formats) {
  std::string out;
  for (size_t i = 0; i < formats.size(); ++i)
    out += (i == 0 ? "'" : i + 1 == formats.size() ? " or '" : ", '") + formats[i] + "'";
  return out;
}

}  // namespace

ActionInput::ActionInput(const std::string& path, std::vector<std::string> formats)
    : name_(display_name(path)),
      input_(path, "a " + formats.at(0) + " stream"),
      unpacker_(nullptr, nullptr, 1 << 16, msgpack::unpack_limit(1 << 16, 1 << 12, 1 << 20, 1 << 20, 1 << 10, 16)) {
  const std::string first_format = formats.at(0);
  // Peek at the first meaningful byte to tell JSON Lines from msgpack.
  while (buffer_.find_first_not_of(" \t\r\n") == std::string::npos && read_more()) {
  }
  const size_t first = buffer_.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) throw Error(name_ + ": empty input: expected a " + first_format + " stream header");
  json_ = buffer_[first] == '{';
  if (!json_) {
    feed_unpacker(buffer_.data(), buffer_.size());
    buffer_.clear();
  }
  const io::Fields* h = next_map();
  if (!h) throw Error(name_ + ": empty input: expected a " + first_format + " stream header");
  const msgpack::object* f = h->find("format");
  if (!f || f->type != msgpack::type::STR)
    throw Error(where() + ": header has no 'format' string: expected format '" + first_format + "'");
  format_.assign(f->via.str.ptr, f->via.str.size);
  if (std::find(formats.begin(), formats.end(), format_) == formats.end())
    throw Error(where() + ": format is '" + shown(format_) + "', expected " + format_list(formats));
  const msgpack::object* v = h->find("version");
  if (!v || v->type != msgpack::type::STR ||
      std::sscanf(std::string(v->via.str.ptr, v->via.str.size).c_str(), "%d.%d", &major_, &minor_) != 2)
    throw Error(where() + ": header has no 'version' string \"MAJOR.MINOR\"");
  if (major_ > kActionsMajor)
    throw Error(where() + ": " + format_ + " version " + std::to_string(major_) + "." + std::to_string(minor_) +
                " is newer than this program reads (major 1)");
  header_handle_ = std::move(handle_);
  header_.emplace(header_handle_.get(), name_ + ": header");
  current_.reset();
  record_ = 0;
}

void ActionInput::feed_unpacker(const char* data, size_t size) {
  unpacker_.reserve_buffer(size);
  std::memcpy(unpacker_.buffer(), data, size);
  unpacker_.buffer_consumed(size);
  fed_ += size;
}

// Appends what the input has now to the text buffer (format detection and JSON Lines).
bool ActionInput::read_more() {
  if (eof_) return false;
  char buf[1 << 16];
  const size_t r = input_.read(buf, sizeof buf);
  if (r == 0) {
    eof_ = true;
    return false;
  }
  buffer_.append(buf, r);
  if (json_ && buffer_.size() > (1u << 24)) throw Error(name_ + ": a line longer than 16 MiB");
  return true;
}

bool ActionInput::next_object(msgpack::object_handle& out) {
  if (json_) {
    for (;;) {
      size_t nl = buffer_.find('\n');
      while (nl == std::string::npos && read_more()) nl = buffer_.find('\n');
      std::string line;
      if (nl == std::string::npos) {
        if (buffer_.empty()) return false;
        line.swap(buffer_);
      } else {
        line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
      }
      ++line_;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;  // blank lines are allowed
      const std::string bytes = json_to_msgpack(line, name_ + ": line " + std::to_string(line_));
      out = msgpack::unpack(bytes.data(), bytes.size());
      return true;
    }
  }
  for (;;) {
    try {
      if (unpacker_.next(out)) {
        record_offset_ = next_start_;
        next_start_ = fed_ - unpacker_.nonparsed_size();
        return true;
      }
    } catch (const std::exception& e) {
      throw Error(name_ + ": byte " + std::to_string(next_start_) + ": record " + std::to_string(record_ + 1) +
                  ": not msgpack data (" + e.what() + ")");
    }
    char buf[1 << 16];
    const size_t r = eof_ ? 0 : input_.read(buf, sizeof buf);
    if (r == 0) {
      eof_ = true;
      // The unpacker keeps a partial object in its own state, so the bytes fed decide, not nonparsed_size().
      if (fed_ > next_start_)
        throw Error(name_ + ": byte " + std::to_string(next_start_) + ": record " + std::to_string(record_ + 1) +
                    ": truncated (" + std::to_string(fed_ - next_start_) + " bytes, then the stream ends)");
      return false;
    }
    feed_unpacker(buf, r);
  }
}

const io::Fields* ActionInput::next_map() {
  if (!next_object(handle_)) {
    current_.reset();
    return nullptr;
  }
  const msgpack::object& o = handle_.get();
  const std::string at = position(record_ + 1);
  if (o.type != msgpack::type::MAP) throw Error(at + ": expected a record (a map)");
  for (uint32_t i = 0; i < o.via.map.size; ++i)
    if (o.via.map.ptr[i].key.type != msgpack::type::STR) throw Error(at + ": expected a record with string keys");
  current_.emplace(o, at);
  return &*current_;
}

const io::Fields* ActionInput::next() {
  if (done_) return nullptr;
  const io::Fields* r = next_map();
  if (!r) {
    done_ = true;
    if (ends_with_end_record(format_, major_, minor_))
      throw Error(name_ + ": " + (json_ ? "line " + std::to_string(line_ + 1) : "byte " + std::to_string(fed_)) + ": " +
                  cut_text(format_, major_, minor_, record_));
    return nullptr;
  }
  if (r->has(kEndOfStreamKey)) {
    check_end_record(*r, record_);
    done_ = true;
    msgpack::object_handle after;
    if (next_object(after))
      throw Error(json_ ? name_ + ": line " + std::to_string(line_) + ": data after the end record: expected the stream to end there"
                        : name_ + ": byte " + std::to_string(record_offset_) + ": data after the end record: expected the stream to end there");
    current_.reset();
    return nullptr;
  }
  ++record_;
  return r;
}

std::string ActionInput::where() const { return position(record_); }

std::string ActionInput::position(uint64_t record) const {
  if (json_) return name_ + ": line " + std::to_string(line_);
  return name_ + ": byte " + std::to_string(record_offset_) + ": record " + std::to_string(record);
}

void ActionInput::action(const io::Fields& record, size_t n, double* out) const {
  std::vector<double> a = record.numbers("action", n);
  for (size_t k = 0; k < n; ++k) {
    if (!std::isfinite(a[k])) record.fail("action", "finite numbers");
    out[k] = a[k];
  }
}

}  // namespace wh::io

namespace wh::io {

bool ActionInput::ends_within(int timeout_ms) {
  if (done_) return true;
  const bool buffered = json_ ? buffer_.find_first_not_of(" \t\r\n") != std::string::npos : fed_ > next_start_;
  if (!buffered && !eof_ && !input_.wait(timeout_ms)) return false;
  // What comes now is the input's end, its end record (a peer that finished writes it before it exits), or another
  // record: only the last means the peer goes on.
  return next() == nullptr;
}

}  // namespace wh::io
