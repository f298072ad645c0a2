// Time one control step of a controller run outside the simulator, over the pipe: this process plays a robot's
// driver, the controller (rollout or moe-run --obs-in) is another process, and they talk through two FIFOs. Each
// step writes one state record and waits for the whole action record: the round trip a driver sees, the
// controller's networks, both processes' reads and writes and the scheduler's wake-ups included. The states are
// a wheely.trajectory's records (wheely-sim's), taken in order and from the start again when they run out.
// Usage: controller_pipe_bench LABEL STATES STEPS RATE_HZ COMMAND [ARG...]
//   RATE_HZ 0: back to back; else each state is sent on its period's tick, as a driver at that rate sends it.
//   Prints LABEL,steps,rate_hz,median_us,p90_us,p99_us,max_us, the first 20 steps (warm-up) left out.
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <msgpack.hpp>

#include "core/error.hpp"
#include "io/formats.hpp"
#include "io/stream.hpp"

using namespace wh;

namespace {

constexpr int kWarmUp = 20;

// The stream's header and records, each packed on its own.
std::vector<std::string> read_packed(const std::string& path) {
  io::Reader in(path, io::kTrajectoryFormat, 1);
  std::vector<std::string> out;
  auto pack = [&](const msgpack::object& o) {
    msgpack::sbuffer b;
    msgpack::pack(b, o);
    out.emplace_back(b.data(), b.size());
  };
  pack(in.header().object());
  while (const io::Fields* r = in.next()) pack(r->object());
  if (out.size() < 2) throw Error(path + ": no records");
  return out;
}

void write_all(int fd, const std::string& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw Error(std::string("write to the controller failed: ") + std::strerror(errno));
    done += static_cast<size_t>(n);
  }
}

// Reads from fd until the unpacker holds one whole object.
void read_object(int fd, msgpack::unpacker& u, msgpack::object_handle& out) {
  while (!u.next(out)) {
    u.reserve_buffer(1 << 16);
    const ssize_t n = ::read(fd, u.buffer(), u.buffer_capacity());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw Error("the controller's action stream ended");
    u.buffer_consumed(static_cast<size_t>(n));
  }
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 6) {
    std::fprintf(stderr, "usage: controller_pipe_bench LABEL STATES STEPS RATE_HZ COMMAND [ARG...]\n");
    return 2;
  }
  const std::string label = argv[1];
  const int steps = std::atoi(argv[3]);
  const double rate = std::atof(argv[4]);
  if (steps <= kWarmUp || rate < 0) {
    std::fprintf(stderr, "controller_pipe_bench: STEPS must be above %d and RATE_HZ 0 or more\n", kWarmUp);
    return 2;
  }
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("controller_pipe_bench_" + std::to_string(::getpid()))).string();
  try {
    const std::vector<std::string> states = read_packed(argv[2]);
    std::filesystem::create_directories(dir);
    const std::string obs_fifo = dir + "/states", act_fifo = dir + "/actions";
    if (::mkfifo(obs_fifo.c_str(), 0600) != 0 || ::mkfifo(act_fifo.c_str(), 0600) != 0)
      throw Error(dir + ": mkfifo failed: " + std::strerror(errno));
    std::vector<std::string> args(argv + 5, argv + argc);
    for (const char* a : {"--obs-in", obs_fifo.c_str(), "-o", act_fifo.c_str()}) args.emplace_back(a);
    const pid_t child = ::fork();
    if (child < 0) throw Error(std::string("fork failed: ") + std::strerror(errno));
    if (child == 0) {
      std::vector<char*> cargs;
      for (std::string& a : args) cargs.push_back(a.data());
      cargs.push_back(nullptr);
      ::execvp(cargs[0], cargs.data());
      std::fprintf(stderr, "controller_pipe_bench: cannot run %s: %s\n", cargs[0], std::strerror(errno));
      std::_Exit(127);
    }
    // The controller opens its actions first, then its states: the same order here.
    const int act = ::open(act_fifo.c_str(), O_RDONLY | O_CLOEXEC);
    const int obs = ::open(obs_fifo.c_str(), O_WRONLY | O_CLOEXEC);
    if (act < 0 || obs < 0) throw Error(std::string("cannot open the FIFOs: ") + std::strerror(errno));
    msgpack::unpacker u;
    msgpack::object_handle h;
    read_object(act, u, h);  // the action stream's header
    write_all(obs, states[0]);
    std::vector<double> us;
    us.reserve(static_cast<size_t>(steps));
    using Clock = std::chrono::steady_clock;
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(rate > 0 ? 1 / rate : 0));
    const auto start = Clock::now();
    for (int s = 0; s < steps; ++s) {
      if (rate > 0) std::this_thread::sleep_until(start + period * s);
      const std::string& record = states[1 + static_cast<size_t>(s) % (states.size() - 1)];
      const auto t0 = std::chrono::steady_clock::now();
      write_all(obs, record);
      read_object(act, u, h);
      const auto t1 = std::chrono::steady_clock::now();
      if (s >= kWarmUp) us.push_back(1e6 * std::chrono::duration<double>(t1 - t0).count());
      if (h.get().type != msgpack::type::MAP) throw Error("the controller answered something other than a record");
    }
    // The states' end record: the stream (wheely-sim's, which has one) ends whole, not cut.
    write_all(obs, io::Map().put(io::kEndOfStreamKey, true).put(io::kEndRecordsKey, steps).bytes());
    ::close(obs);
    ::close(act);
    int status = 0;
    ::waitpid(child, &status, 0);
    std::filesystem::remove_all(dir);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) throw Error("the controller did not exit 0");
    std::printf("%s,%zu,%g,%.1f,%.1f,%.1f,%.1f\n", label.c_str(), us.size(), rate, percentile(us, 0.5),
                percentile(us, 0.9), percentile(us, 0.99), *std::max_element(us.begin(), us.end()));
  } catch (const std::exception& e) {
    std::filesystem::remove_all(dir);
    std::fprintf(stderr, "controller_pipe_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
