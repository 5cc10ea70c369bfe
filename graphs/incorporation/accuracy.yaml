name: accuracy
description: >
  Tool incorporation against the simulator's ground truth (thesis 4.3-4.5): every tool-pose
  (default: the 50 built-in tools x 3 grasps) is shown to the simulated depth camera from the
  five exploration views; the reconstruction graph's chain (reconstruct_tool -> tool_frame) and
  the pose-estimation chain (tool_canonical_cloud + the same views -> estimate_pose) run side by
  side, and incorporation_accuracy compares both with the truth. Writes accuracy.json,
  accuracy.md (per family), accuracy.csv and pictures/<tool>_phi<phi>.png (clouds, frame axes
  and tooltips from two viewpoints).
params:
  tools: {default: [], doc: "built-in tool names; empty = the 50 of the default library"}
  phis: {default: [-90, 0, 90], doc: "grasp orientations, degrees"}
  seed: {default: 1, doc: seed of the depth noise}
nodes:
  poses: {type: sim_tool_poses, params: {tools: "${tools}", phis: "${phis}"}}
  camera: {type: sim_camera_views, params: {views: [0, 1, 2, 3, 4], seed: "${seed}"}}
  reconstruct: {type: reconstruct_tool, params: {views_per_pose: 5}}
  frame: {type: tool_frame}
  model: {type: tool_canonical_cloud}
  estimate: {type: estimate_pose, params: {views_per_pose: 5}}
  accuracy: {type: incorporation_accuracy}
  table: {type: csv_sink, params: {path: accuracy.csv}}
edges:
  - {from: poses.pose, to: camera.pose}
  - {from: camera.view, to: reconstruct.view}
  - {from: reconstruct.model, to: frame.in}
  - {from: poses.pose, to: model.pose}
  - {from: camera.view, to: estimate.view}
  - {from: model.model, to: estimate.model}
  - {from: poses.pose, to: accuracy.pose}
  - {from: reconstruct.model, to: accuracy.reconstructed}
  - {from: reconstruct.report, to: accuracy.reports}
  - {from: frame.frame, to: accuracy.frames}
  - {from: estimate.pose, to: accuracy.estimates}
  - {from: estimate.oriented, to: accuracy.posed}
  - {from: accuracy.summary, to: table.record}
