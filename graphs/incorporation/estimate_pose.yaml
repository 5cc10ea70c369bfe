name: estimate_pose
description: >
  Pose estimation of known tools (thesis 4.5.2): the canonical model of each tool-pose's tool
  is aligned to its views (one at a time, the next view as a retry, up to five) with feasibility
  checks; writes poses.csv (P, phi_deg, delta_cm, tilt_deg, tooltip, fit, or the failure) and the
  oriented models.
params:
  tools: {default: [rake2, hoe3, hook5, shovel1, stick4], doc: built-in tool names}
  phis: {default: [-90, 0, 90], doc: "grasp orientations, degrees"}
nodes:
  poses: {type: sim_tool_poses, params: {tools: "${tools}", phis: "${phis}"}}
  camera: {type: sim_camera_views, params: {views: [0, 1, 2, 3, 4]}}
  model: {type: tool_canonical_cloud}
  estimate: {type: estimate_pose, params: {views_per_pose: 5}}
  oriented: {type: cloud_file_sink, params: {directory: oriented, prefix: oriented_}}
  table: {type: csv_sink, params: {path: poses.csv}}
edges:
  - {from: poses.pose, to: camera.pose}
  - {from: poses.pose, to: model.pose}
  - {from: camera.view, to: estimate.view}
  - {from: model.model, to: estimate.model}
  - {from: estimate.pose, to: table.record}
  - {from: estimate.oriented, to: oriented.cloud}
