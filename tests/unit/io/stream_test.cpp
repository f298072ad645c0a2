// Stream library: round trips, and every kind of bad input stops with a one-line error naming the byte offset.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "io/formats.hpp"
#include "io/stream.hpp"
#include "../test_support.hpp"

using namespace wh::io;

namespace {

StreamHeader test_header(const std::string& format = "wheely.test", int major = 1) {
  StreamHeader h;
  h.format = format;
  h.version_major = major;
  h.producer = "stream_test 0";
  h.args.put("seed", 7);
  return h;
}

std::string stream_bytes(int records) {
  std::string bytes = header_map(test_header()).bytes();
  for (int i = 0; i < records; ++i) {
    Map r;
    r.put("i", i).put("x", 0.5 * i).put("name", "r" + std::to_string(i));
    bytes += r.bytes();
  }
  return bytes;
}

std::string error_of(const std::string& bytes, const std::string& format = "wheely.test", int major = 1) {
  return wh::test::error_of([&] {
    auto r = Reader::from_memory(bytes, "in.mp", format, major);
    while (r->next()) {
    }
  });
}

}  // namespace

TEST(Stream, FileRoundTripPreservesValuesAndOrder) {
  std::string path = wh::test::temp_dir("io_test") + "/rt.mp";
  {
    Writer w(path);
    w.write_header(test_header());
    for (int i = 0; i < 1000; ++i) {
      Map r;
      r.put("i", i).put("v", std::vector<double>{1.0 * i, -2.5, 1e-9}).put("f", std::vector<float>{0.25f}).put("ok", i % 2 == 0);
      Map nested;
      nested.put("a", "b");
      r.put("nested", nested);
      w.write(r);
    }
    w.commit();
  }
  Reader r(path, "wheely.test", 1);
  EXPECT_EQ(r.format(), "wheely.test");
  EXPECT_EQ(r.header().string("producer"), "stream_test 0");
  EXPECT_EQ(r.header().map("args").integer("seed"), 7);
  int n = 0;
  while (const Fields* f = r.next()) {
    EXPECT_EQ(f->integer("i"), n);
    auto v = f->numbers("v", 3);
    EXPECT_DOUBLE_EQ(v[0], n);
    EXPECT_DOUBLE_EQ(v[2], 1e-9);
    EXPECT_FLOAT_EQ(f->floats("f")[0], 0.25f);
    EXPECT_EQ(f->boolean("ok"), n % 2 == 0);
    EXPECT_EQ(f->map("nested").string("a"), "b");
    ++n;
  }
  EXPECT_EQ(n, 1000);
}

TEST(Stream, SameRecordsGiveIdenticalBytes) {
  std::string d = wh::test::temp_dir("io_test");
  for (const char* name : {"/a.mp", "/b.mp"}) {
    Writer w(d + name);
    w.write_header(test_header());
    Map r;
    r.put("x", 1.25).put("y", std::vector<int>{1, 2, 3});
    w.write(r);
    w.commit();
  }
  EXPECT_EQ(wh::test::read_file(d + "/a.mp"), wh::test::read_file(d + "/b.mp"));
}

TEST(Stream, UncommittedFileLeavesNothingUnderFinalName) {
  std::string d = wh::test::temp_dir("io_test") + "/uncommitted";
  std::filesystem::create_directories(d);
  {
    Writer w(d + "/out.mp");
    w.write_header(test_header());
    // destroyed without commit, as when a program fails part-way
  }
  EXPECT_FALSE(std::filesystem::exists(d + "/out.mp"));
  EXPECT_TRUE(std::filesystem::is_empty(d));
}

TEST(Stream, CommitReplacesExistingFileAtomically) {
  std::string path = wh::test::temp_dir("io_test") + "/replace.mp";
  std::ofstream(path) << "old";
  Writer w(path);
  w.write_header(test_header());
  EXPECT_EQ(wh::test::read_file(path), "old");  // still the old file until commit
  w.commit();
  EXPECT_NE(wh::test::read_file(path), "old");
}

TEST(Stream, TruncatedRecordNamesOffset) {
  std::string bytes = stream_bytes(3);
  size_t header_len = header_map(test_header()).bytes().size();
  std::string err = error_of(bytes.substr(0, bytes.size() - 2));
  EXPECT_NE(err.find("in.mp: byte "), std::string::npos) << err;
  EXPECT_NE(err.find("truncated"), std::string::npos) << err;
  (void)header_len;
}

TEST(Stream, GarbageIsRejected) {
  std::string err = error_of(std::string("\xc1\xc1\xc1garbage", 10));
  EXPECT_NE(err.find("byte 0"), std::string::npos) << err;
  EXPECT_NE(err.find("not msgpack"), std::string::npos) << err;
  std::string text = error_of("hello world, this is plain text\n");
  EXPECT_FALSE(text.empty());
}

TEST(Stream, GarbageAfterHeaderNamesItsOffset) {
  std::string h = header_map(test_header()).bytes();
  std::string err = error_of(h + std::string("\xc1", 1));
  EXPECT_NE(err.find("byte " + std::to_string(h.size())), std::string::npos) << err;
}

TEST(Stream, WrongFormatIsRejected) {
  std::string err = error_of(stream_bytes(1), "wheely.policy");
  EXPECT_NE(err.find("format is 'wheely.test', expected 'wheely.policy'"), std::string::npos) << err;
}

TEST(Stream, NewerMajorVersionIsRejected) {
  std::string bytes = header_map(test_header("wheely.test", 2)).bytes();
  std::string err = error_of(bytes, "wheely.test", 1);
  EXPECT_NE(err.find("newer"), std::string::npos) << err;
  EXPECT_EQ(error_of(header_map(test_header("wheely.test", 1)).bytes(), "wheely.test", 1), "");
}

TEST(Stream, AbsurdLengthFieldIsRejectedWithoutAllocating) {
  std::string h = header_map(test_header()).bytes();
  // array32 claiming 4 billion elements, then nothing
  std::string err = error_of(h + std::string("\xdd\xff\xff\xff\xff", 5) + std::string(64, '\0'));
  EXPECT_NE(err.find("length field out of range"), std::string::npos) << err;
  // str32 of 4 GB with 64 bytes behind it: the parser waits for data it never gets, so it is a truncation
  err = error_of(h + std::string("\xdb\xff\xff\xff\xf0", 5) + std::string(64, 'a'));
  EXPECT_NE(err.find("byte " + std::to_string(h.size()) + ": truncated"), std::string::npos) << err;
}

TEST(Stream, OversizedRecordIsRejectedBeforeItIsBuffered) {
  ReaderLimits small;
  small.max_record_bytes = 1000;
  std::string h = header_map(test_header()).bytes();
  std::string bytes = h + std::string("\xdb\x00\x10\x00\x00", 5) + std::string(1 << 20, 'a');
  try {
    auto r = Reader::from_memory(bytes, "big.mp", "wheely.test", 1, small);
    r->next();
    FAIL() << "no error";
  } catch (const wh::Error& e) {
    EXPECT_NE(std::string(e.what()).find("record longer than 1000 bytes"), std::string::npos) << e.what();
  }
}

TEST(Stream, NonMapRecordIsRejected) {
  msgpack::sbuffer b;
  msgpack::pack(b, 42);
  std::string err = error_of(header_map(test_header()).bytes() + std::string(b.data(), b.size()));
  EXPECT_NE(err.find("(a map)"), std::string::npos) << err;
}

TEST(Stream, EmptyInputIsRejected) {
  EXPECT_NE(error_of("").find("empty input"), std::string::npos);
}

TEST(Stream, MissingFieldNamesRecordAndField) {
  auto r = Reader::from_memory(stream_bytes(1), "in.mp", "wheely.test", 1);
  const Fields* f = r->next();
  ASSERT_NE(f, nullptr);
  try {
    f->number("nope");
    FAIL();
  } catch (const wh::Error& e) {
    EXPECT_NE(std::string(e.what()).find("field 'nope'"), std::string::npos);
  }
  EXPECT_THROW(f->number("name"), wh::Error);  // a string, not a number
}

TEST(Stream, JsonLinesAreValidAndNanBecomesNull) {
  msgpack::sbuffer b;
  Map m;
  m.put("s", "a\"b\n").put("n", std::nan("")).put("v", std::vector<int>{1, -2});
  m.pack_into(b);
  auto oh = msgpack::unpack(b.data(), b.size());
  std::string out;
  to_json(oh.get(), out);
  EXPECT_EQ(out, "{\"s\":\"a\\\"b\\n\",\"n\":null,\"v\":[1,-2]}");
}

TEST(Stream, RefusesBinaryToTerminal) {
  // A pseudo-terminal stands in for stdout, so the refusal is checked under ctest too (where stdout is a pipe).
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) GTEST_SKIP() << "no pseudo-terminal here";
  const int terminal = ::open(::ptsname(master), O_RDWR | O_NOCTTY);
  ASSERT_GE(terminal, 0);
  std::fflush(stdout);
  const int saved = ::dup(STDOUT_FILENO);
  ASSERT_GE(::dup2(terminal, STDOUT_FILENO), 0);
  ASSERT_TRUE(::isatty(STDOUT_FILENO));
  EXPECT_THROW(Writer("-"), wh::UsageError);
  WriterOptions o;
  o.json = true;
  EXPECT_NO_THROW(Writer("-", o));
  ::dup2(saved, STDOUT_FILENO);
  for (int fd : {saved, terminal, master}) ::close(fd);
}

TEST(Stream, DirectLogKeepsFinishedRecordsAndResumesAtACheckpoint) {
  std::string path = wh::test::temp_dir("io_test") + "/log.mp";
  long long after_two = 0;
  StreamHeader log_header = test_header(kTrainLogFormat);
  log_header.version_minor = kTrainLogMinor;
  {
    WriterOptions o;
    o.direct = true;
    Writer w(path, o);
    w.write_header(log_header);
    w.publish();  // in place, as at the first checkpoint: from here on every record reaches the log as written
    for (int i = 0; i < 5; ++i) {
      Map r;
      r.put("i", i);
      w.write(r);
      if (i == 1) after_two = w.bytes_written();
    }
    // no commit: as if the program were killed here; the records are on disk all the same
  }
  {
    // A killed run's log has no end record: it is read to its last whole record, and the reader says so.
    Reader r(path, kTrainLogFormat, 1);
    int n = 0;
    while (r.next()) ++n;
    EXPECT_EQ(n, 5);
    EXPECT_TRUE(r.cut());
    EXPECT_EQ(r.cut_note().rfind(path + ": note: no end record after 5 records", 0), 0u) << r.cut_note();
  }
  {
    WriterOptions o;
    o.direct = true;
    o.resume_at = after_two;  // a checkpoint taken after record 1
    o.resume_records = 2;
    Writer w(path, o);
    Map r;
    r.put("i", 2);
    w.write(r);
    w.commit();
  }
  Reader r(path, kTrainLogFormat, 1);
  std::vector<int64_t> seen;
  while (const Fields* f = r.next()) seen.push_back(f->integer("i"));
  EXPECT_EQ(seen, (std::vector<int64_t>{0, 1, 2}));  // and the end record, counting the two copied, checked
  EXPECT_FALSE(r.cut());
}

TEST(Stream, AFullDiskLeavesADirectLogWholeToItsLastRecord) {
  // A file size limit stands in for a full disk: the write that crosses it is cut short, the next one fails.
  const std::string path = wh::test::temp_dir("io_test") + "/full.mp";
  WriterOptions o;
  o.direct = true;
  Writer w(path, o);
  w.write_header(test_header());
  w.publish();
  struct sigaction ignore {}, old_action {};
  ignore.sa_handler = SIG_IGN;
  ::sigaction(SIGXFSZ, &ignore, &old_action);
  struct rlimit old_limit {};
  ::getrlimit(RLIMIT_FSIZE, &old_limit);
  struct rlimit limit = old_limit;
  limit.rlim_cur = static_cast<rlim_t>(w.bytes_written() + 1000);
  ::setrlimit(RLIMIT_FSIZE, &limit);
  std::string error;
  int written = 0;
  try {
    for (; written < 100; ++written) {
      Map r;
      r.put("i", written).put("pad", std::string(300, 'x'));
      w.write(r);
    }
  } catch (const wh::Error& e) {
    error = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old_limit);
  ::sigaction(SIGXFSZ, &old_action, nullptr);
  EXPECT_NE(error.find(path + ": write failed: "), std::string::npos) << error;
  EXPECT_EQ(static_cast<long long>(std::filesystem::file_size(path)), w.bytes_written());
  Reader r(path, "wheely.test", 1);
  int n = 0;
  while (r.next()) ++n;  // no truncated last record
  EXPECT_EQ(n, written);
  EXPECT_GT(n, 0);
}

namespace {
// A ppo-train log with these iteration records (JSON Lines when json); returns its length (and in *crc the
// checksum a checkpoint records).
// Each record took `seconds` a step of its iteration (a wall-clock field, as the trainer's).
long long write_log(const std::string& path, const std::vector<int>& iterations, bool json, uint32_t* crc = nullptr,
                    double seconds = 0.25) {
  WriterOptions o;
  o.json = json;
  o.direct = true;
  o.checksum = 0;
  Writer w(path, o);
  StreamHeader h = test_header(kTrainLogFormat);
  h.version_minor = kTrainLogMinor;
  w.write_header(h);
  for (int i : iterations) {
    Map r;
    r.put("iteration", i).put("mean_reward", 0.5 * i).put("action_std", 0.3f * static_cast<float>(i));
    r.put("time_total", seconds * i);
    w.write(r);
  }
  const long long before_end = w.bytes_written();  // what a checkpoint records: the end record comes at commit
  if (crc) *crc = *w.checksum();
  w.commit();
  return before_end;
}

// A checkpoint at this iteration that records this length of its log (and its checksum, unless crc < 0: a
// checkpoint written before it was recorded).
void write_checkpoint(const std::string& path, int iteration, long long log_bytes, long long crc = -1) {
  Map state;
  state.put("iteration", iteration).put("log_bytes", log_bytes);
  if (crc >= 0) state.put("log_crc32", crc);
  write_object_file(path, test_header(kCheckpointFormat), state);
}

void overwrite(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }
}  // namespace

TEST(Stream, AResumedLogMustBeTheRunsOwnUpToItsCheckpoint) {
  const std::string dir = wh::test::temp_dir("io_test");
  const std::string log = dir + "/run.log", ck = dir + "/run.ck";
  auto problem = [&](bool json) { return wh::test::error_of([&] { check_log_to_resume(log, json, ck); }); };
  for (bool json : {false, true}) {
    SCOPED_TRACE(json ? "JSON Lines" : "msgpack");
    const long long three = write_log(log, {1, 2, 3}, json);
    const std::string good = wh::test::read_file(log);
    write_checkpoint(ck, 3, three);
    EXPECT_EQ(problem(json), "");
    // The run went on past its checkpoint and died inside a record: the checkpoint's bytes are still whole.
    write_log(log, {1, 2, 3, 4, 5}, json);
    overwrite(log, wh::test::read_file(log).substr(0, wh::test::read_file(log).size() - 3));
    EXPECT_EQ(problem(json), "");
    EXPECT_NE(problem(!json).find(json ? ": JSON Lines, and this run writes msgpack" : ": not JSON Lines"),
              std::string::npos) << problem(!json);
    overwrite(log, good.substr(0, static_cast<size_t>(three) - 1));
    EXPECT_NE(problem(json).find(log + ": shorter than the " + std::to_string(three) + " bytes"), std::string::npos)
        << problem(json);
    std::string rollout = good;
    rollout.replace(rollout.find("trainlog"), 8, "rollout_");
    overwrite(log, rollout);
    EXPECT_NE(problem(json).find("'wheely.rollout_'"), std::string::npos) << problem(json);
    std::string garbage = good;  // the first record's first byte
    garbage[json ? good.find('\n') + 1 : header_map(test_header(kTrainLogFormat)).bytes().size()] = json ? '}' : '\xc1';
    overwrite(log, garbage);
    EXPECT_NE(problem(json).find(log + ": "), std::string::npos) << problem(json);
    // Another run's log: more iterations in the checkpoint's bytes, or a record out of order.
    write_checkpoint(ck, 2, three);
    overwrite(log, good);
    EXPECT_NE(problem(json).find(log + ": its first " + std::to_string(three) +
                                 " bytes hold 3 iterations, and the checkpoint is at iteration 2"),
              std::string::npos) << problem(json);
    write_checkpoint(ck, 3, write_log(log, {1, 3, 4}, json));
    EXPECT_NE(problem(json).find("field 'iteration': expected 2, the next"), std::string::npos) << problem(json);
    std::filesystem::remove(log);
    EXPECT_NE(problem(json).find(log + ": not found: expected the log of the run being resumed"), std::string::npos);
    // A checkpoint of a run that wrote no log cannot continue one.
    write_checkpoint(ck, 3, 0);
    EXPECT_NE(wh::test::error_of<wh::BadValue>([&] { check_log_to_resume(log, json, ck); }).find("wrote no log"),
              std::string::npos);
  }
}

TEST(Stream, AResumedLogMustBeTheObjectsItsCheckpointsChecksumCovers) {
  const std::string dir = wh::test::temp_dir("io_test");
  const std::string log = dir + "/sum.log", ck = dir + "/sum.ck";
  auto problem = [&](bool json) { return wh::test::error_of([&] { check_log_to_resume(log, json, ck); }); };
  // The checksum leaves the wall-clock fields out and is the same for either form: every run of the same settings
  // records the same checkpoint.
  uint32_t msgpack_crc = 0, json_crc = 0, slower_crc = 0;
  write_log(log, {1, 2, 3}, false, &msgpack_crc);
  write_log(log, {1, 2, 3}, true, &json_crc);
  write_log(log, {1, 2, 3}, false, &slower_crc, 0.5);
  EXPECT_EQ(msgpack_crc, json_crc);
  EXPECT_EQ(msgpack_crc, slower_crc);
  uint32_t other_crc = 0;
  write_log(log, {1, 2, 4}, false, &other_crc);
  EXPECT_NE(msgpack_crc, other_crc);
  for (bool json : {false, true}) {
    SCOPED_TRACE(json ? "JSON Lines" : "msgpack");
    uint32_t crc = 0;
    const long long three = write_log(log, {1, 2, 3}, json, &crc);
    const std::string good = wh::test::read_file(log);
    write_checkpoint(ck, 3, three, crc);
    EXPECT_EQ(problem(json), "");
    EXPECT_EQ(check_log_to_resume(log, json, ck), std::optional<uint32_t>(crc));
    // Shaped as the run's log, and not its objects: each passed the shape check and was copied into the new log.
    const std::string differs = log + ": not this run's log up to its checkpoint (the checksum of its header and "
                                      "first 3 records differs from the one " + ck + " records)";
    std::string number = good;  // a number inside a record: 1.5 as 1.7, or a byte of its float64
    if (json)
      number.replace(number.find("1.5"), 3, "1.7");
    else
      number[number.find("\xcb\x3f\xf8") + 3] = '\x01';
    std::string seed = good;  // the header's args: seed 7 as 8
    seed[json ? seed.find("\"seed\":7") + 7 : seed.find("seed") + 4] = json ? '8' : '\x08';
    std::string key = good;  // a key of the header's args
    key[key.find("seed")] = 'S';
    for (const std::string& changed : {number, seed, key}) {
      ASSERT_EQ(changed.size(), good.size());
      overwrite(log, changed);
      EXPECT_EQ(problem(json).rfind(differs, 0), 0u) << problem(json);
    }
    // A wall-clock field is the run's to differ in (time_total 0.5 as 0.7), and bytes past the checkpoint's are not
    // its concern (the run went on and died inside a record).
    std::string clock = good;
    if (json)
      clock.replace(clock.find("\"time_total\":0.5"), 16, "\"time_total\":0.7");
    else
      clock[clock.find("time_total\xcb\x3f\xe0") + 13] = '\x01';
    ASSERT_NE(clock, good);
    overwrite(log, clock + "\x01\x02");
    EXPECT_EQ(problem(json), "");
    // A checkpoint written before the checksum was recorded: the log's shape alone is checked.
    overwrite(log, number);
    write_checkpoint(ck, 3, three);
    EXPECT_EQ(problem(json), "");
  }
}

TEST(Stream, JsonKeepsIntegersBeyondTwoToThe53ExactAsStrings) {
  Map m;
  m.put("small", uint64_t{1} << 53).put("seed", uint64_t{18446744073709551557ull}).put("low", int64_t{-(1LL << 60)});
  std::string bytes = m.bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  std::string json;
  to_json(oh.get(), json);
  EXPECT_EQ(json, "{\"small\":9007199254740992,\"seed\":\"18446744073709551557\",\"low\":\"-1152921504606846976\"}");
}

namespace {
// A wheely.rollout stream of this minor version with n records, written by the Writer (JSON Lines when json).
std::string rollout_stream(int minor, int n, bool json = false) {
  const std::string path = wh::test::temp_dir("io_test") + (json ? "/end.jsonl" : "/end.mp");
  WriterOptions o;
  o.json = json;
  Writer w(path, o);
  StreamHeader h = test_header(kRolloutFormat);
  h.version_minor = minor;
  w.write_header(h);
  for (int i = 0; i < n; ++i) w.write(Map().put("kind", "episode").put("episode", i));
  w.commit();
  return wh::test::read_file(path);
}

// The records a reader returns from these bytes.
int records_of(const std::string& bytes, const std::string& format = kRolloutFormat) {
  auto r = Reader::from_memory(bytes, "in.mp", format, 1);
  int n = 0;
  while (r->next()) ++n;
  return n;
}
}  // namespace

TEST(Stream, AStreamEndsWithItsEndRecordCountingTheRecordsBeforeIt) {
  const std::string bytes = rollout_stream(3, 3);
  const std::string end = Map().put("end_of_stream", true).put("records", 3).bytes();
  ASSERT_GT(bytes.size(), end.size());
  EXPECT_EQ(bytes.substr(bytes.size() - end.size()), end);
  EXPECT_EQ(records_of(bytes), 3);  // the end record is the end, not a fourth record
  const std::string json = rollout_stream(3, 2, true);
  EXPECT_EQ(json.substr(json.rfind('\n', json.size() - 2) + 1), "{\"end_of_stream\":true,\"records\":2}\n");
  EXPECT_EQ(records_of(rollout_stream(3, 0)), 0);
  // A single-object file has none.
  const std::string path = wh::test::temp_dir("io_test") + "/object.mp";
  write_object_file(path, test_header(kPolicyFormat), Map().put("a", 1));
  EXPECT_EQ(wh::test::read_file(path), [] {
    Map m = header_map(test_header(kPolicyFormat));
    m.put("a", 1);
    return m.bytes();
  }());
}

TEST(Stream, AStreamCutAtARecordBoundaryIsAnErrorSayingSo) {
  const std::string whole = rollout_stream(3, 3);
  const size_t header = header_map([] {
                          StreamHeader h = test_header(kRolloutFormat);
                          h.version_minor = 3;
                          return h;
                        }()).bytes().size();
  const size_t record = Map().put("kind", "episode").put("episode", 0).bytes().size();
  for (int kept = 0; kept <= 3; ++kept) {
    const size_t cut = header + static_cast<size_t>(kept) * record;
    EXPECT_EQ(error_of(whole.substr(0, cut), kRolloutFormat),
              "in.mp: byte " + std::to_string(cut) + ": the stream was cut: it ends after " + std::to_string(kept) +
                  " records without its end record (every wheely.rollout 1.3 stream ends with one: the program "
                  "writing it did not finish)");
  }
  // Older versions have none, and end where their bytes do.
  const std::string old = rollout_stream(3, 3).substr(0, header + 3 * record);
  std::string old_header_bytes = old;
  old_header_bytes.replace(old_header_bytes.find("1.3"), 3, "1.2");
  EXPECT_EQ(records_of(old_header_bytes), 3);
  EXPECT_EQ(records_of(old_header_bytes.substr(0, header + record)), 1);
  // A file's first bytes (a log up to its checkpoint) need none either.
  ReaderLimits prefix;
  prefix.end = header + 2 * record;
  auto r = Reader::from_memory(whole, "in.mp", kRolloutFormat, 1, prefix);
  int n = 0;
  while (r->next()) ++n;
  EXPECT_EQ(n, 2);
}

TEST(Stream, AnEndRecordWithAnotherCountOrBytesAfterItIsAnError) {
  const std::string whole = rollout_stream(3, 3);
  const std::string end = Map().put("end_of_stream", true).put("records", 3).bytes();
  const std::string body = whole.substr(0, whole.size() - end.size());
  const std::string at = "in.mp: byte " + std::to_string(body.size()) + ": ";
  EXPECT_EQ(error_of(body + Map().put("end_of_stream", true).put("records", 2).bytes(), kRolloutFormat),
            at + "field 'records': expected the count of the records before the end record, 3 (records are missing "
                 "or were added)");
  EXPECT_EQ(error_of(body + Map().put("end_of_stream", true).bytes(), kRolloutFormat),
            at + "field 'records': expected to be present");
  EXPECT_EQ(error_of(body + Map().put("end_of_stream", false).put("records", 3).bytes(), kRolloutFormat),
            at + "field 'end_of_stream': expected true (the end record)");
  EXPECT_EQ(error_of(whole + Map().put("kind", "episode").bytes(), kRolloutFormat),
            "in.mp: byte " + std::to_string(whole.size()) + ": data after the end record: expected the stream to end there");
  EXPECT_EQ(error_of(whole + whole, kRolloutFormat),
            "in.mp: byte " + std::to_string(whole.size()) + ": data after the end record: expected the stream to end there");
  // An old version's end record is an end record too (a log of 1.0 resumed by this version ends with one).
  std::string old = whole;
  old.replace(old.find("1.3"), 3, "1.0");
  EXPECT_EQ(records_of(old), 3);
}

TEST(Stream, AStreamOfAVersionWithoutTheEndRecordIsNotWrittenNow) {
  const std::string path = wh::test::temp_dir("io_test") + "/old.mp";
  Writer w(path);
  StreamHeader h = test_header(kRolloutFormat);
  h.version_minor = 2;
  EXPECT_EQ(wh::test::error_of([&] { w.write_header(h); }),
            path + ": wheely.rollout 1.2: a stream written now is version 1.3 or later (it ends with the end record)");
}
