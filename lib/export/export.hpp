// Writing a controller out for a robot (rollout and moe-run --export): the format a file's extension names, an
// ONNX model (.onnx) or one C99 source file (.c), written whole or not at all.
#pragma once
#include <string>

#include "export/model.hpp"

namespace wh::exporter {

enum class Format { onnx, c };

// The format `path`'s extension names; throws BadValue (the "export" setting) for any other.
Format format_of(const std::string& path);
// Writes m to path in the format its extension names; `producer` ("rollout 0.1.0") is recorded in the file.
// Throws BadValue for an unknown extension, Error when the file cannot be written.
void write_model(const Model& m, const std::string& path, const std::string& producer);

}  // namespace wh::exporter
