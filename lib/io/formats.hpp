// The names of the stream formats that more than one part of the library writes or reads, each defined once.
#pragma once

namespace wh::io {

inline constexpr const char* kTrajectoryFormat = "wheely.trajectory";
inline constexpr const char* kActionsFormat = "wheely.actions";
inline constexpr const char* kObservationsFormat = "wheely.observations";
inline constexpr const char* kPolicyFormat = "wheely.policy";
inline constexpr const char* kGateFormat = "wheely.gate";
inline constexpr const char* kCheckpointFormat = "wheely.checkpoint";
inline constexpr const char* kTrainLogFormat = "wheely.trainlog";
inline constexpr const char* kRolloutFormat = "wheely.rollout";

}  // namespace wh::io
