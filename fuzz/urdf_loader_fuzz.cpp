// libFuzzer target: any text fed to the URDF loader either gives a model or fails with wh::Error, never worse
// (no crash, no sanitizer report, no stack overflow from a link cycle); so must its package:// URI parser.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.hpp"
#include "robot/urdf.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    // Meshes refused: the fuzzer must not read files named by its inputs.
    wh::robot::LoadOptions no_meshes;
    no_meshes.allow_meshes = false;
    no_meshes.ros_package_path = false;
    wh::robot::Model m = wh::robot::parse_urdf(xml, "/nonexistent", "fuzz.urdf", no_meshes);
    std::vector<double> q(m.joints.size(), 0.1);
    (void)m.forward_kinematics(q);
    (void)m.total_mass();
  } catch (const wh::Error&) {
    // the expected way to reject bad input
  }
  try {
    // The package:// parser on the same bytes; with no directories to search it touches no file.
    (void)wh::robot::resolve_package_uri(xml, {});
  } catch (const wh::Error&) {
  }
  return 0;
}
