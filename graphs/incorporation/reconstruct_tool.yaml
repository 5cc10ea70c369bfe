name: reconstruct_tool
description: >
  Tool incorporation without a model (thesis 4.3-4.5.1): each tool-pose is shown to the
  simulated depth camera from the five exploration views; the views are segmented,
  back-projected into the hand frame, filtered and merged by ICP into an oriented model; its
  tool frame, base frame and tooltip are estimated and the canonical model is saved as PCD.
  Writes frames.csv, reconstruction.csv, oriented/*.pcd and canonical/*.pcd into the run
  directory.
params:
  tools: {default: [rake2, hoe3, hook5, shovel1, stick4], doc: built-in tool names}
  phis: {default: [-90, 0, 90], doc: "grasp orientations, degrees"}
nodes:
  poses: {type: sim_tool_poses, params: {tools: "${tools}", phis: "${phis}"}}
  camera: {type: sim_camera_views, params: {views: [0, 1, 2, 3, 4]}}
  reconstruct: {type: reconstruct_tool, params: {views_per_pose: 5}}
  frame: {type: tool_frame}
  oriented: {type: cloud_file_sink, params: {directory: oriented, prefix: oriented_}}
  canonical: {type: cloud_file_sink, params: {directory: canonical, prefix: canonical_}}
  frames: {type: csv_sink, params: {path: frames.csv}}
  report: {type: csv_sink, params: {path: reconstruction.csv}}
edges:
  - {from: poses.pose, to: camera.pose}
  - {from: camera.view, to: reconstruct.view}
  - {from: reconstruct.model, to: frame.in}
  - {from: reconstruct.model, to: oriented.cloud}
  - {from: reconstruct.report, to: report.record}
  - {from: frame.frame, to: frames.record}
  - {from: frame.canonical, to: canonical.cloud}
