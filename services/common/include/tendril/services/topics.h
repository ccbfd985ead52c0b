#pragma once

// Topic names (ROS 2 convention: "rt/" + the ROS topic name) and the QoS
// profile of each, as deploy/profiles/tendril_profiles.xml defines them.

namespace tendril::services::topics {

inline constexpr const char* kArmState = "rt/tendril/arm/state";
inline constexpr const char* kArmCommand = "rt/tendril/arm/command";
inline constexpr const char* kTipColor = "rt/tendril/tip_camera/color";
inline constexpr const char* kTipDepth = "rt/tendril/tip_camera/depth";
inline constexpr const char* kTipCameraInfo =
    "rt/tendril/tip_camera/camera_info";
inline constexpr const char* kPartialMesh = "rt/tendril/perception/mesh";
inline constexpr const char* kGraspRequest = "rt/tendril/planner/request";
inline constexpr const char* kKnots = "rt/tendril/planner/knots";
inline constexpr const char* kPlannerStatus = "rt/tendril/planner/status";
inline constexpr const char* kExecutorControl = "rt/tendril/executor/control";
inline constexpr const char* kExecutorStatus = "rt/tendril/executor/status";
inline constexpr const char* kSimContacts = "rt/tendril/sim/contacts";

}  // namespace tendril::services::topics
