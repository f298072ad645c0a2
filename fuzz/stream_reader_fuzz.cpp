// libFuzzer target: any byte string fed to the stream reader either parses or fails with wh::Error, never worse.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.hpp"
#include "io/stream.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  wh::io::ReaderLimits limits;
  limits.max_record_bytes = 1 << 20;  // keep single inputs cheap; the limit path itself is exercised
  try {
    auto reader = wh::io::Reader::from_memory(bytes, "fuzz", "", 1, limits);
    std::string json;
    while (const wh::io::Fields* f = reader->next()) {
      // Touch the accessors the programs use, on whatever fields happen to be there.
      if (f->has("t")) (void)f->find("t");
      try {
        (void)f->number("t");
      } catch (const wh::Error&) {
      }
      try {
        (void)f->vec3("base_pos");
      } catch (const wh::Error&) {
      }
      json.clear();
      wh::io::to_json(f->object(), json);
    }
  } catch (const wh::Error&) {
    // the expected way to reject bad input
  }
  return 0;
}
