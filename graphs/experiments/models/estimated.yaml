name: models_estimated
description: >
  Oriented models for the experiments from pose estimation (thesis 4.5.2): each tool-pose is
  shown to the simulated depth camera, and the tool's canonical model is aligned to the view;
  the model as held in the estimated pose goes downstream, and the actions aim the estimated
  tooltip (the true tool does the physics). Included by drag_affordances.yaml when
  models=estimated.
params:
  seed: {default: 1, doc: seed of the depth noise}
  views: {default: [0, 1, 2], doc: "exploration views offered to pose estimation (it uses the first that gives a feasible pose)"}
inputs:
  pose: {type: ToolPose, to: pose.in, doc: "the tool-poses (tool and grasp) the models are for"}
  truth: {type: PointCloud, frame: hand, to: truth.in, doc: "the simulator's oriented models: the true tool surface in the true grasp"}
outputs:
  oriented: {type: PointCloud, frame: hand, from: oriented.out, doc: "the oriented model of each tool-pose that the features are computed on"}
  tooltip: {type: Record, from: estimate.pose, doc: "the tooltip each tool-pose's actions aim (estimate_pose's pose record: ok, tooltip_x/y/z in the hand frame)"}
nodes:
  pose: {type: pass_through, doc: tool-poses}
  truth: {type: pass_through, doc: "the simulator's oriented models (unused here)"}
  camera: {type: sim_camera_views, params: {views: "${views}", seed: "${seed}"}}
  model: {type: tool_canonical_cloud}
  estimate: {type: estimate_pose, params: {views_per_pose: 3}}
  oriented: {type: pass_through, doc: the posed canonical models}
edges:
  - {from: pose.out, to: camera.pose}
  - {from: pose.out, to: model.pose}
  - {from: camera.view, to: estimate.view}
  - {from: model.model, to: estimate.model}
  - {from: estimate.oriented, to: oriented.in}
