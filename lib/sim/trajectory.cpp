#include "sim/trajectory.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include "io/error.hpp"

namespace wh::sim {

io::Map trajectory_header(const World& world) {
  const robot::Model& m = world.model();
  const SimConfig& c = world.config();
  io::Map h;
  h.put("robot", m.path);
  h.put("robot_name", m.name);
  h.put("robot_mass", m.total_mass());
  h.put("joint_names", world.joint_map().names);
  std::vector<std::string> bodies;
  for (const robot::Body& b : m.bodies) bodies.push_back(b.name);
  h.put("body_names", bodies);
  std::vector<std::string> control;
  for (size_t k = 0; k < world.action_size(); ++k)
    control.push_back(world.joint_map().velocity_control[k] ? "velocity" : "position");
  h.put("joint_control", control);
  h.put("default_joint_pos", world.joint_map().default_pos);
  h.put("dt", c.dt);
  h.put("decimation", c.decimation);
  h.put("control_dt", c.control_dt());
  h.put("solver", solver_name(world.solver()));
  h.put("friction", world.friction());
  io::Map gains;
  gains.put("leg_kp", c.leg_kp).put("leg_kd", c.leg_kd).put("leg_action_scale", c.leg_action_scale);
  gains.put("wheel_kp", c.wheel_kp).put("wheel_kd", c.wheel_kd).put("wheel_action_scale", c.wheel_action_scale);
  gains.put("action_clip", c.action_clip);
  h.put("control", gains);
  return h;
}

io::Map state_record(const World& world, const StepLabels& labels, const double* action) {
  const State& s = world.state();
  io::Map r;
  r.put("t", s.t).put("step", s.step).put("episode", labels.episode);
  r.put("terrain", labels.terrain).put("level", labels.level).put("tile", labels.tile);
  r.put("base_pos", s.base_pos).put("base_quat", s.base_quat);
  r.put("base_lin_vel", s.base_lin_vel).put("base_ang_vel", s.base_ang_vel);
  r.put("base_lin_vel_body", s.base_lin_vel_body).put("base_ang_vel_body", s.base_ang_vel_body);
  r.put("imu_ang_vel", s.imu_ang_vel).put("projected_gravity", s.projected_gravity).put("imu_lin_acc", s.imu_lin_acc);
  r.put("joint_pos", s.joint_pos).put("joint_vel", s.joint_vel).put("joint_torque", s.joint_torque);
  r.put("joint_target", s.joint_target);
  r.put("power", s.power).put("energy", s.energy);
  std::vector<bool> touch(s.body_contact.begin(), s.body_contact.end());
  r.put("body_contact", touch).put("contact_force", s.contact_force).put("ground_force", s.ground_force);
  r.put("contacts", s.contacts).put("self_contacts", s.self_contacts);
  r.put("blown_up", s.blown_up);
  if (action) r.put("action", std::vector<double>(action, action + world.action_size()));
  return r;
}

// ---------------------------------------------------------------- JSON

namespace {

class JsonParser {
 public:
  JsonParser(const std::string& text, const std::string& where, msgpack::sbuffer& out)
      : s_(text), where_(where), out_(out), pk_(out) {}

  void parse() {
    value(0);
    skip_ws();
    if (i_ != s_.size()) fail("unexpected text after the value");
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(where_ + ": not valid JSON at column " + std::to_string(i_ + 1) + ": " + what);
  }
  void skip_ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\r' || s_[i_] == '\n')) ++i_;
  }
  bool literal(const char* word) {
    size_t n = std::strlen(word);
    if (s_.compare(i_, n, word) != 0) return false;
    i_ += n;
    return true;
  }
  void value(int depth) {
    if (depth > 32) fail("nesting deeper than 32");
    skip_ws();
    if (i_ >= s_.size()) fail("expected a value");
    const char c = s_[i_];
    if (c == '{') object(depth);
    else if (c == '[') array(depth);
    else if (c == '"') {
      std::string str = string();
      pk_.pack(str);
    } else if (literal("true")) pk_.pack_true();
    else if (literal("false")) pk_.pack_false();
    else if (literal("null")) pk_.pack_nil();
    else number();
  }
  void object(int depth) {
    ++i_;
    // msgpack needs the map size before the entries: pack them aside, then prefix the count.
    skip_ws();
    if (i_ < s_.size() && s_[i_] == '}') {
      ++i_;
      pk_.pack_map(0);
      return;
    }
    msgpack::sbuffer inner;
    uint32_t n = 0;
    for (;;) {
      skip_ws();
      if (i_ >= s_.size() || s_[i_] != '"') fail("expected a string key");
      std::string key = string();
      skip_ws();
      if (i_ >= s_.size() || s_[i_] != ':') fail("expected ':'");
      ++i_;
      JsonParser sub(s_, where_, inner);
      sub.pk_.pack(key);
      sub.i_ = i_;
      sub.value(depth + 1);
      i_ = sub.i_;
      ++n;
      if (!another_item('}')) break;
    }
    pk_.pack_map(n);
    out_.write(inner.data(), inner.size());
  }
  // After an element: true on ',' (another follows), false on the closing bracket; anything else is an error.
  bool another_item(char close) {
    skip_ws();
    if (i_ < s_.size() && (s_[i_] == ',' || s_[i_] == close)) return s_[i_++] == ',';
    fail(std::string("expected ',' or '") + close + "'");
  }
  void array(int depth) {
    ++i_;
    skip_ws();
    if (i_ < s_.size() && s_[i_] == ']') {
      ++i_;
      pk_.pack_array(0);
      return;
    }
    msgpack::sbuffer inner;
    uint32_t n = 0;
    for (;;) {
      JsonParser sub(s_, where_, inner);
      sub.i_ = i_;
      sub.value(depth + 1);
      i_ = sub.i_;
      ++n;
      if (!another_item(']')) break;
    }
    pk_.pack_array(n);
    out_.write(inner.data(), inner.size());
  }
  std::string string() {
    ++i_;
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      char c = s_[i_++];
      if (static_cast<unsigned char>(c) < 0x20) fail("control character in a string");
      if (c != '\\') {
        out.push_back(c);
        continue;
      }
      if (i_ >= s_.size()) fail("unfinished escape");
      char e = s_[i_++];
      switch (e) {
        case '"': out.push_back('"'); break;
        case '\\': out.push_back('\\'); break;
        case '/': out.push_back('/'); break;
        case 'b': out.push_back('\b'); break;
        case 'f': out.push_back('\f'); break;
        case 'n': out.push_back('\n'); break;
        case 'r': out.push_back('\r'); break;
        case 't': out.push_back('\t'); break;
        case 'u': {
          if (i_ + 4 > s_.size()) fail("short \\u escape");
          unsigned cp = 0;
          for (int k = 0; k < 4; ++k) {
            char h = s_[i_++];
            cp <<= 4;
            if (h >= '0' && h <= '9') cp |= static_cast<unsigned>(h - '0');
            else if (h >= 'a' && h <= 'f') cp |= static_cast<unsigned>(h - 'a' + 10);
            else if (h >= 'A' && h <= 'F') cp |= static_cast<unsigned>(h - 'A' + 10);
            else fail("bad \\u escape");
          }
          if (cp < 0x80) out.push_back(static_cast<char>(cp));
          else if (cp < 0x800) {
            out.push_back(static_cast<char>(0xC0 | (cp >> 6)));
            out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
          } else {
            out.push_back(static_cast<char>(0xE0 | (cp >> 12)));
            out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
            out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
          }
          break;
        }
        default: fail("unknown escape");
      }
    }
    if (i_ >= s_.size()) fail("unterminated string");
    ++i_;
    return out;
  }
  void number() {
    const size_t start = i_;
    if (i_ < s_.size() && s_[i_] == '-') ++i_;
    bool digits = false, integral = true;
    while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_, digits = true;
    if (i_ < s_.size() && s_[i_] == '.') {
      integral = false;
      ++i_;
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_, digits = true;
    }
    if (!digits) {
      i_ = start;
      fail("expected a value");
    }
    if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      integral = false;
      ++i_;
      if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
      if (i_ >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[i_]))) fail("bad exponent");
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    const std::string tok = s_.substr(start, i_ - start);
    if (integral && tok.size() < 18) {
      pk_.pack(static_cast<int64_t>(std::strtoll(tok.c_str(), nullptr, 10)));
    } else {
      pk_.pack(std::strtod(tok.c_str(), nullptr));
    }
  }

  const std::string& s_;
  const std::string& where_;
  msgpack::sbuffer& out_;
  msgpack::packer<msgpack::sbuffer> pk_;
  size_t i_ = 0;
};

std::string display(const std::string& path) { return path == "-" ? "<stdin>" : path; }

}  // namespace

std::string json_to_msgpack(const std::string& text, const std::string& where) {
  msgpack::sbuffer buf;
  JsonParser(text, where, buf).parse();
  return std::string(buf.data(), buf.size());
}

// ---------------------------------------------------------------- ActionInput

ActionInput::ActionInput(const std::string& path)
    : name_(display(path)),
      unpacker_(nullptr, nullptr, 1 << 16, msgpack::unpack_limit(1 << 16, 1 << 12, 1 << 20, 1 << 20, 1 << 10, 16)) {
  if (path == "-") {
    fd_ = STDIN_FILENO;
  } else {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw Error(name_ + ": cannot open: " + std::strerror(errno));
    owns_fd_ = true;
    struct stat st;
    if (::fstat(fd_, &st) == 0 && S_ISDIR(st.st_mode)) throw Error(name_ + ": is a directory, expected an action stream");
  }
  // Peek at the first meaningful byte to tell JSON Lines from msgpack.
  while (buffer_.find_first_not_of(" \t\r\n") == std::string::npos && read_more()) {
  }
  const size_t first = buffer_.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) throw Error(name_ + ": empty input: expected a wheely.actions stream header");
  json_ = buffer_[first] == '{';
  if (!json_) {
    unpacker_.reserve_buffer(buffer_.size());
    std::memcpy(unpacker_.buffer(), buffer_.data(), buffer_.size());
    unpacker_.buffer_consumed(buffer_.size());
    fed_ = buffer_.size();
    buffer_.clear();
  }
  const io::Fields* h = next();
  record_ = 0;
  if (!h) throw Error(name_ + ": empty input: expected a wheely.actions stream header");
  const msgpack::object* f = h->find("format");
  if (!f || f->type != msgpack::type::STR)
    throw Error(where() + ": header has no 'format' string: expected format 'wheely.actions'");
  format_.assign(f->via.str.ptr, f->via.str.size);
  if (format_ != kActionsFormat && format_ != kTrajectoryFormat)
    throw Error(where() + ": format is '" + format_ + "', expected 'wheely.actions' or 'wheely.trajectory'");
  const msgpack::object* v = h->find("version");
  int major = 0, minor = 0;
  if (!v || v->type != msgpack::type::STR ||
      std::sscanf(std::string(v->via.str.ptr, v->via.str.size).c_str(), "%d.%d", &major, &minor) != 2)
    throw Error(where() + ": header has no 'version' string \"MAJOR.MINOR\"");
  if (major > kActionsMajor)
    throw Error(where() + ": " + format_ + " version " + std::to_string(major) + "." + std::to_string(minor) +
                " is newer than this program reads (major 1)");
}

ActionInput::~ActionInput() {
  if (owns_fd_ && fd_ >= 0) ::close(fd_);
}

// Appends what the input has now to the text buffer (format detection and JSON Lines).
bool ActionInput::read_more() {
  if (eof_) return false;
  char buf[1 << 16];
  ssize_t r;
  do {
    r = ::read(fd_, buf, sizeof buf);
  } while (r < 0 && errno == EINTR);
  if (r < 0) throw Error(name_ + ": read failed: " + std::strerror(errno));
  if (r == 0) {
    eof_ = true;
    return false;
  }
  buffer_.append(buf, static_cast<size_t>(r));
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
    ssize_t r;
    do {
      r = eof_ ? 0 : ::read(fd_, buf, sizeof buf);
    } while (r < 0 && errno == EINTR);
    if (r < 0) throw Error(name_ + ": read failed: " + std::strerror(errno));
    if (r == 0) {
      eof_ = true;
      // The unpacker keeps a partial object in its own state, so the bytes fed decide, not nonparsed_size().
      if (fed_ > next_start_)
        throw Error(name_ + ": byte " + std::to_string(next_start_) + ": record " + std::to_string(record_ + 1) +
                    ": truncated (" + std::to_string(fed_ - next_start_) + " bytes, then the stream ends)");
      return false;
    }
    unpacker_.reserve_buffer(static_cast<size_t>(r));
    std::memcpy(unpacker_.buffer(), buf, static_cast<size_t>(r));
    unpacker_.buffer_consumed(static_cast<size_t>(r));
    fed_ += static_cast<uint64_t>(r);
  }
}

const io::Fields* ActionInput::next() {
  if (!next_object(handle_)) {
    current_.reset();
    return nullptr;
  }
  ++record_;
  const msgpack::object& o = handle_.get();
  if (o.type != msgpack::type::MAP) throw Error(where() + ": expected a record (a map)");
  for (uint32_t i = 0; i < o.via.map.size; ++i)
    if (o.via.map.ptr[i].key.type != msgpack::type::STR) throw Error(where() + ": expected a record with string keys");
  current_.emplace(o, where());
  return &*current_;
}

std::string ActionInput::where() const {
  if (json_) return name_ + ": line " + std::to_string(line_);
  return name_ + ": byte " + std::to_string(record_offset_) + ": record " + std::to_string(record_);
}

void ActionInput::action(const io::Fields& record, size_t n, double* out) const {
  std::vector<double> a = record.numbers("action", n);
  for (size_t k = 0; k < n; ++k) {
    if (!std::isfinite(a[k])) record.fail("action", "finite numbers");
    out[k] = a[k];
  }
}

// ---------------------------------------------------------------- RecordSink

RecordSink::RecordSink(const std::string& path, bool json, bool lockstep) : lockstep_(lockstep), json_(json) {
  if (lockstep_) {
    if (path != "-") throw UsageError("lockstep output goes to stdout: drop -o (use tee to keep a copy)");
    if (!json_ && ::isatty(STDOUT_FILENO))
      throw UsageError("refusing to write a binary msgpack stream to a terminal: use -o FILE, a pipe, or --json");
    return;
  }
  io::WriterOptions o;
  o.json = json;
  writer_ = std::make_unique<io::Writer>(path, o);
}

void RecordSink::write(const io::Map& record) {
  if (!lockstep_) {
    writer_->write(record);
    return;
  }
  std::string bytes = record.bytes();
  if (json_) {
    msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
    line_.clear();
    io::to_json(oh.get(), line_);
    line_.push_back('\n');
    bytes.swap(line_);
  }
  io::write_all(STDOUT_FILENO, bytes.data(), bytes.size(), "<stdout>");
}

void RecordSink::commit() {
  if (writer_) writer_->commit();
}

}  // namespace wh::sim
