// SIGINT and SIGTERM as a request to stop a long run: recorded for the run to see, and ending whatever system call
// it waited in (an open(2) or write(2) on a FIFO nobody reads), which then gives up instead of waiting on.
#pragma once

namespace wh {

// From now on SIGINT and SIGTERM set stop_signal() and interrupt the system call under way (no SA_RESTART).
void catch_stop_signals();
// The stop signal caught since catch_stop_signals() (SIGINT or SIGTERM), or 0.
int stop_signal();

}  // namespace wh
