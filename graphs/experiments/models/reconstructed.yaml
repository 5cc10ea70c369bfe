name: models_reconstructed
description: >
  Oriented models for the experiments reconstructed from five exploration views of the held
  tool (thesis 4.3: segmentation, seg2cloud, filters, ICP merge), without any model of the
  tool; the actions aim the reconstruction's tooltip (the true tool does the physics). Included
  by drag_affordances.yaml when models=reconstructed.
params:
  seed: {default: 1, doc: seed of the depth noise}
inputs:
  pose: {type: ToolPose, to: pose.in, doc: "the tool-poses (tool and grasp) the models are for"}
  truth: {type: PointCloud, frame: hand, to: truth.in, doc: "the simulator's oriented models: the true tool surface in the true grasp"}
outputs:
  oriented: {type: PointCloud, frame: hand, from: oriented.out, doc: "the oriented model of each tool-pose that the features are computed on"}
  tooltip: {type: Record, from: frame.frame, doc: "the tooltip each tool-pose's actions aim (tool_frame's record of the reconstruction: tooltip_x/y/z in the hand frame)"}
nodes:
  pose: {type: pass_through, doc: tool-poses}
  truth: {type: pass_through, doc: "the simulator's oriented models (unused here)"}
  camera: {type: sim_camera_views, params: {views: [0, 1, 2, 3, 4], seed: "${seed}"}}
  reconstruct: {type: reconstruct_tool, params: {views_per_pose: 5}}
  oriented: {type: pass_through, doc: the reconstructed models}
  frame: {type: tool_frame}
edges:
  - {from: pose.out, to: camera.pose}
  - {from: camera.view, to: reconstruct.view}
  - {from: reconstruct.model, to: oriented.in}
  - {from: reconstruct.model, to: frame.in}
