name: models_truth
description: >
  Oriented models for the experiments: the simulator's own (the true tool surface in the true
  grasp). Included by drag_affordances.yaml when models=truth (the default). Every model source
  has the same interface: inputs pose (tool-poses) and truth (the true oriented models), outputs
  oriented (the models the features are computed on) and tooltip (the tooltip the actions aim).
params:
  seed: {default: 1, doc: "unused (the other model sources draw depth noise from it)"}
inputs:
  pose: {type: ToolPose, to: pose.in, doc: "the tool-poses (tool and grasp) the models are for"}
  truth: {type: PointCloud, frame: hand, to: truth.in, doc: "the simulator's oriented models: the true tool surface in the true grasp"}
outputs:
  oriented: {type: PointCloud, frame: hand, from: oriented.out, doc: "the oriented model of each tool-pose that the features are computed on"}
  tooltip: {type: Record, from: tooltip.tooltip, doc: "the tooltip each tool-pose's actions aim (columns tooltip_x/y/z, hand frame): here the true one"}
nodes:
  pose: {type: pass_through, doc: "tool-poses"}
  truth: {type: pass_through, doc: the simulator's oriented models}
  oriented: {type: pass_through, doc: the models used downstream}
  tooltip: {type: true_tooltip}
edges:
  - {from: truth.out, to: oriented.in}
  - {from: pose.out, to: tooltip.pose}
