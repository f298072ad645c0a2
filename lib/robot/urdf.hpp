// URDF files into a Model of rigid bodies: fixed joints merged into their parent.
#pragma once
#include <string>

#include "robot/model.hpp"

namespace wh::robot {

struct LoadOptions {
  bool allow_meshes = true;  // false: a mesh collision is an error (thread-parallel simulation)
};

// Parse a URDF file; mesh paths resolve relative to the file. Throws wh::Error naming the file and element.
Model load_urdf(const std::string& path, const LoadOptions& options = {});
// Parse URDF text; base_dir resolves mesh paths, name is used in messages.
Model parse_urdf(const std::string& xml, const std::string& base_dir, const std::string& name,
                 const LoadOptions& options = {});

}  // namespace wh::robot
