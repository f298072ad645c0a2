// libFuzzer target: any bytes fed to the action-stream reader (wheely-sim replay and pipe; msgpack or JSON Lines)
// either read as records of 16 finite actions or fail with wh::Error, never worse.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.hpp"
#include "io/action_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // The reader takes a path, as the program does: the input goes through an in-memory file.
  int fd = ::memfd_create("actions", MFD_CLOEXEC);
  if (fd < 0) return 0;
  for (size_t done = 0; done < size;) {
    ssize_t n = ::write(fd, data + done, size - done);
    if (n <= 0) {
      ::close(fd);
      return 0;
    }
    done += static_cast<size_t>(n);
  }
  try {
    wh::io::ActionInput in("/proc/self/fd/" + std::to_string(fd));
    double action[16];
    while (const wh::io::Fields* r = in.next()) {
      try {
        in.action(*r, 16, action);
      } catch (const wh::Error&) {
      }
    }
  } catch (const wh::Error&) {
    // the expected way to reject bad input
  }
  ::close(fd);
  return 0;
}
