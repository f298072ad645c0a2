// URDF files into a Model: fixed joints merged, massless frames kept, package:// meshes resolved.
#pragma once
#include <string>
#include <vector>

#include "robot/model.hpp"

namespace wh::robot {

struct LoadOptions {
  bool allow_meshes = true;  // false: a mesh collision is an error (thread-parallel simulation)
  std::vector<std::string> package_paths;  // where package://NAME/ meshes are looked for, first to last
  bool ros_package_path = true;            // then in $ROS_PACKAGE_PATH (colon-separated), as ROS tools do
};

// The directories package:// URIs are resolved in: options.package_paths, then $ROS_PACKAGE_PATH's.
std::vector<std::string> package_search_path(const LoadOptions& options);
// The file package://NAME/PATH names: PATH under the first of dirs that holds NAME as DIR/NAME or DIR/share/NAME
// (a ROS 2 install prefix) or is itself named NAME. Throws wh::Error naming the URI and where it looked.
std::string resolve_package_uri(const std::string& uri, const std::vector<std::string>& dirs);

// Parse a URDF file; mesh paths resolve relative to the file, package:// ones through package_search_path. Throws wh::Error naming the file and element.
Model load_urdf(const std::string& path, const LoadOptions& options = {});
// Parse URDF text; base_dir resolves mesh paths, name is used in messages.
Model parse_urdf(const std::string& xml, const std::string& base_dir, const std::string& name,
                 const LoadOptions& options = {});

}  // namespace wh::robot
