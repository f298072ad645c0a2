// Stop signals: SIGINT and SIGTERM are recorded and end the blocking call they arrive in instead of restarting it.
// Each case runs in a child process, whose signal dispositions the other tests never see.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>

#include "core/stop_signal.hpp"
#include "../test_support.hpp"

TEST(CoreStopSignal, IsRecordedAndEndsABlockingRead) {
  for (int sig : {SIGINT, SIGTERM}) {
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const int status = wh::test::exit_status_under_signal(
        [&] {
          // Nobody writes: only a signal ends the read, with EINTR (under SA_RESTART it read on for ever).
          char c;
          while (::read(fds[0], &c, 1) < 0 && errno == EINTR && wh::stop_signal() == 0) {
          }
          return wh::stop_signal() == sig ? 0 : 1;
        },
        sig);
    EXPECT_EQ(status, 0) << "signal " << sig;
    ::close(fds[0]);
    ::close(fds[1]);
  }
}
