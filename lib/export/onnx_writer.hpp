// An exported model as an ONNX file: one graph that takes the raw observation (and, for a controller that reads
// a history, the caller's earlier raw observations) and gives what the controller computes: its action and the
// joint targets the simulator would command (a gate also its experts' weights; a selector its class
// probabilities), with the normaliser inside the graph. Layout of the inputs and outputs: docs/formats.md.
#pragma once
#include <string>

#include "export/model.hpp"

namespace wh::exporter {

// The ONNX model file's bytes; `producer` names the program that wrote it ("rollout 0.1.0").
std::string onnx_model(const Model& m, const std::string& producer);

}  // namespace wh::exporter
