// Where a stream-writing program sends its stream: the settings of -o/--output and --json.
#pragma once
#include <string>

namespace wh::io {

struct OutputOptions {
  std::string output = "-";  // a file (written atomically) or "-" for stdout
  bool json = false;         // JSON Lines instead of msgpack
};

}  // namespace wh::io
