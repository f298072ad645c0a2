// OutputFile: whole or nothing onto regular files, straight through to FIFOs and devices, nothing else damaged.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <thread>

#include "core/error.hpp"
#include "io/output_file.hpp"
#include "io/stream.hpp"
#include "../test_support.hpp"

using namespace wh::io;
namespace fs = std::filesystem;

namespace {

// A fresh directory per test, so leftover temporary files are easy to count.
std::string fresh_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("wheely_output_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

void spit(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

size_t entries(const std::string& dir) { return static_cast<size_t>(std::distance(fs::directory_iterator(dir), {})); }

mode_t mode_of(const std::string& path) {
  struct stat st;
  EXPECT_EQ(::lstat(path.c_str(), &st), 0);
  return st.st_mode;
}

}  // namespace

TEST(OutputFile, NewFileAppearsOnlyOnCommit) {
  std::string d = fresh_dir("new");
  {
    OutputFile f(d + "/out.bin");
    f.write("abc");
    EXPECT_FALSE(fs::exists(d + "/out.bin"));
    f.commit();
  }
  EXPECT_EQ(wh::test::read_file(d + "/out.bin"), "abc");
  EXPECT_EQ(entries(d), 1u);
}

TEST(OutputFile, UncommittedLeavesTheOldFileAndNoTemporary) {
  std::string d = fresh_dir("uncommitted");
  spit(d + "/out.bin", "old");
  {
    OutputFile f(d + "/out.bin");
    f.write("new bytes");
  }
  EXPECT_EQ(wh::test::read_file(d + "/out.bin"), "old");
  EXPECT_EQ(entries(d), 1u);
}

TEST(OutputFile, ReplacingKeepsTheFilesMode) {
  std::string d = fresh_dir("mode");
  spit(d + "/out.bin", "old");
  ::chmod((d + "/out.bin").c_str(), 0640);
  write_file(d + "/out.bin", "new");
  EXPECT_EQ(wh::test::read_file(d + "/out.bin"), "new");
  EXPECT_EQ(mode_of(d + "/out.bin") & 07777, 0640u);
}

TEST(OutputFile, SymlinkIsFollowedToItsTarget) {
  std::string d = fresh_dir("symlink");
  spit(d + "/target.bin", "old");
  fs::create_symlink("target.bin", d + "/link.bin");
  write_file(d + "/link.bin", "new");
  EXPECT_TRUE(S_ISLNK(mode_of(d + "/link.bin")));
  EXPECT_EQ(wh::test::read_file(d + "/target.bin"), "new");
  // A link to a file not there yet creates the file it names.
  fs::create_symlink(d + "/later.bin", d + "/dangling.bin");
  write_file(d + "/dangling.bin", "made");
  EXPECT_TRUE(S_ISLNK(mode_of(d + "/dangling.bin")));
  EXPECT_EQ(wh::test::read_file(d + "/later.bin"), "made");
  EXPECT_EQ(entries(d), 4u);
}

TEST(OutputFile, ReadOnlyFileIsRefusedAndKept) {
  std::string d = fresh_dir("readonly");
  spit(d + "/out.bin", "old");
  ::chmod((d + "/out.bin").c_str(), 0444);
  try {
    write_file(d + "/out.bin", "new");
    FAIL() << "a read-only file was replaced";
  } catch (const wh::Error& e) {
    EXPECT_NE(std::string(e.what()).find("read-only"), std::string::npos) << e.what();
  }
  EXPECT_EQ(wh::test::read_file(d + "/out.bin"), "old");
  EXPECT_EQ(mode_of(d + "/out.bin") & 07777, 0444u);
  EXPECT_EQ(entries(d), 1u);
}

TEST(OutputFile, FifoIsWrittenThroughNotReplaced) {
  std::string d = fresh_dir("fifo");
  std::string fifo = d + "/pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = wh::test::read_file(fifo); });
  {
    Writer w(fifo);
    Map m;
    m.put("format", "wheely.test");
    w.write(m);
    w.commit();
  }
  reader.join();
  EXPECT_TRUE(S_ISFIFO(mode_of(fifo)));
  EXPECT_EQ(got, Map().put("format", "wheely.test").bytes());
  EXPECT_EQ(entries(d), 1u);
}

TEST(OutputFile, DevNullStaysACharacterDevice) {
  {
    OutputFile f("/dev/null");
    EXPECT_FALSE(f.replaces());
    f.write("discarded");
    f.commit();
  }
  EXPECT_TRUE(S_ISCHR(mode_of("/dev/null")));
}

TEST(OutputFile, DirectoryIsRefused) {
  std::string d = fresh_dir("dir");
  fs::create_directory(d + "/sub");
  EXPECT_THROW(OutputFile f(d + "/sub"), wh::Error);
  EXPECT_TRUE(fs::is_directory(d + "/sub"));
}

TEST(OutputFile, FullDeviceIsAnError) {
  OutputFile f("/dev/full");
  EXPECT_THROW(f.write("x"), wh::Error);
}

TEST(OutputFile, FatalSignalRemovesTheTemporaryFile) {
  std::string d = fresh_dir("signal");
  spit(d + "/out.bin", "old");
  pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    OutputFile f(d + "/out.bin");
    f.write("half");
    ::raise(SIGTERM);
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);
  EXPECT_EQ(wh::test::read_file(d + "/out.bin"), "old");
  EXPECT_EQ(entries(d), 1u);
}

TEST(OutputFile, AStopSignalEndsAWaitForAFifosReader) {
  const std::string d = fresh_dir("stop");
  const std::string fifo = d + "/out.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // No reader: the open waited for one for ever, SIGTERM restarting it.
  auto stopped_with = [&](const std::string& expect) {
    return [&fifo, expect] {
      try {
        OutputFile f(fifo);
        f.write(std::string(1 << 20, 'x'));  // more than a pipe holds
      } catch (const wh::Stopped& e) {
        return e.signal == SIGTERM && std::string(e.what()) == fifo + expect ? 0 : 1;
      }
      return 2;
    };
  };
  EXPECT_EQ(wh::test::exit_status_under_signal(stopped_with(": not written (no reader opened it)"), SIGTERM), 0);
  // A reader that reads nothing: the write waited for ever.
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(reader, 0);
  EXPECT_EQ(wh::test::exit_status_under_signal(
                stopped_with(": not written whole (its reader took nothing for a second)"), SIGTERM),
            0);
  ::close(reader);
  fs::remove_all(d);
}

TEST(OutputFile, AfterAStopSignalAFifosReaderStillGetsItAll) {
  const std::string d = fresh_dir("stop_reader");
  const std::string fifo = d + "/out.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string bytes(1 << 18, 'y');  // four times what a pipe holds
  const pid_t writer = ::fork();
  ASSERT_GE(writer, 0);
  if (writer == 0) {
    wh::catch_stop_signals();
    ::raise(SIGTERM);  // stopping already: the reader waiting in its open still gets the output, whole
    ::usleep(200 * 1000);
    try {
      OutputFile f(fifo);
      f.write(bytes);
      f.commit();
    } catch (const std::exception&) {
      ::_exit(1);
    }
    ::_exit(wh::stop_signal() == SIGTERM ? 0 : 2);
  }
  std::ifstream in(fifo, std::ios::binary);
  ::usleep(300 * 1000);  // a slow reader, within the second a stopping writer waits
  const std::string got((std::istreambuf_iterator<char>(in)), {});
  int status = 0;
  ASSERT_EQ(::waitpid(writer, &status, 0), writer);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
  EXPECT_EQ(got.size(), bytes.size());
  EXPECT_TRUE(got == bytes);
  fs::remove_all(d);
}

TEST(OutputFile, ExitWithoutUnwindingRemovesTheTemporaryFile) {
  std::string d = fresh_dir("exit");
  pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto* f = new OutputFile(d + "/out.bin");  // never destroyed: exit() as libgomp calls it
    f->write("half");
    std::exit(1);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(entries(d), 0u);
}

TEST(OutputFile, PublishPutsTheFileInPlaceAndWritesGoOnThere) {
  const std::string d = fresh_dir("publish");
  spit(d + "/log", "old");
  {
    OutputFile f(d + "/log");
    f.write("head ");
    EXPECT_EQ(wh::test::read_file(d + "/log"), "old") << "the old file stays until publish";
    f.publish();
    EXPECT_EQ(wh::test::read_file(d + "/log"), "head ");
    EXPECT_EQ(entries(d), 1u) << "no temporary file once published";
    f.write("tail");
    EXPECT_EQ(wh::test::read_file(d + "/log"), "head tail") << "later writes land in the published file";
    // Destroyed without commit (a run that fails later): what was published stays.
  }
  EXPECT_EQ(wh::test::read_file(d + "/log"), "head tail");
  EXPECT_EQ(entries(d), 1u);
  fs::remove_all(d);
}

TEST(OutputFile, ResumedDirectLogKeepsTheOldOneWholeUntilPublished) {
  const std::string d = fresh_dir("resume");
  spit(d + "/log", "0123456789");
  WriterOptions o;
  o.direct = true;
  o.resume_at = 4;
  {
    Writer w(d + "/log", o);
    EXPECT_EQ(w.bytes_written(), 4);
    EXPECT_EQ(wh::test::read_file(d + "/log"), "0123456789") << "not cut back before the resumed run publishes";
  }
  EXPECT_EQ(wh::test::read_file(d + "/log"), "0123456789") << "a resume that fails leaves the old log whole";
  EXPECT_EQ(entries(d), 1u);
  {
    Writer w(d + "/log", o);
    w.publish();
    EXPECT_EQ(wh::test::read_file(d + "/log"), "0123") << "published: the old log up to the checkpoint";
  }
  o.resume_at = 5;
  EXPECT_THROW(Writer(d + "/log", o), wh::Error) << "shorter than the checkpoint says";
  EXPECT_EQ(wh::test::read_file(d + "/log"), "0123");
  fs::remove_all(d);
}
