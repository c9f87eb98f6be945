"use strict";
// Forward kinematics of a recorded model (dexhand::record::KinematicDescription), the same
// product as the library's forward_kinematics:
//   X_i = X_parent(i) * placement_i * motion_i(q_i)   (X_parent = base for a root joint)
//   X_tip = X_parent(tip) * offset_tip
// with motion = rotation by q about the axis (revolute) or translation by q along it
// (prismatic).

function prepareModel(desc) {
  return {
    desc,
    base: Pose.fromPlacement(desc.base),
    placements: desc.joints.map((j) => Pose.fromPlacement(j.placement)),
    offsets: desc.tips.map((t) => Pose.fromPlacement(t.offset)),
  };
}

// Returns {jointPoses, jointOrigins, tipPositions} (world frame, m) for configuration q.
function forwardKinematics(model, q) {
  const joints = model.desc.joints;
  const jointPoses = new Array(joints.length);
  for (let i = 0; i < joints.length; i++) {
    const j = joints[i];
    const parent = j.parent === null ? model.base : jointPoses[j.parent];
    const fixed = Pose.compose(parent, model.placements[i]);
    const motion = j.motion === "revolute"
      ? { R: M3.axisAngle(j.axis, q[i]), p: [0, 0, 0] }
      : { R: M3.identity(), p: V3.scale(j.axis, q[i]) };
    jointPoses[i] = Pose.compose(fixed, motion);
  }
  const tipPositions = model.desc.tips.map((t, k) => {
    const parent = t.parent === null ? model.base : jointPoses[t.parent];
    return Pose.compose(parent, model.offsets[k]).p;
  });
  return {
    jointPoses,
    jointOrigins: jointPoses.map((x) => x.p),
    tipPositions,
  };
}
