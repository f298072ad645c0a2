// libFuzzer target: any text fed to the URDF loader either gives a model or fails with wh::Error, never worse
// (no crash, no sanitizer report, no stack overflow from a link cycle).
#include <cstddef>
#include <cstdint>
#include <string>

#include "io/error.hpp"
#include "robot/model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    // Meshes refused: the fuzzer must not read files named by its inputs.
    wh::robot::Model m = wh::robot::parse_urdf(xml, "/nonexistent", "fuzz.urdf", {.allow_meshes = false});
    std::vector<double> q(m.joints.size(), 0.1);
    (void)m.forward_kinematics(q);
    (void)m.total_mass();
  } catch (const wh::Error&) {
    // the expected way to reject bad input
  }
  return 0;
}
