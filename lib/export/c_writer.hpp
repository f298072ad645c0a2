// An exported model as one dependency-free C99 source file for a microcontroller: the weights as static const
// arrays, the arithmetic in plain loops (math.h's expm1f, tanhf and expf alone), and for a controller that reads a
// history a state struct that keeps it. Its functions, NAME_step and friends, are listed in docs/formats.md.
#pragma once
#include <string>

#include "export/model.hpp"

namespace wh::exporter {

// The C identifier a file's stem gives ("stairs-up" -> "stairs_up"; a leading digit gets "model_" before it).
std::string c_identifier(const std::string& stem);
// A float as a C float literal that reads back as the same float ("0.5f", "-1.00000012f", "1.0f", "2.99999995e-08f").
std::string c_float(float v);
// The C file's text, its functions prefixed with `name` (a C identifier); `producer` names the writing program.
std::string c_source(const Model& m, const std::string& name, const std::string& producer);

}  // namespace wh::exporter
