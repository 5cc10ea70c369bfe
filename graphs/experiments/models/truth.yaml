name: models_truth
description: >
  Oriented models for the experiments: the simulator's own (the true tool surface in the true
  grasp). Included by drag_affordances.yaml when models=truth (the default). Every model source
  has the same three nodes: pose (tool-poses in), truth (the true oriented models in) and
  oriented (the models the features are computed on, out).
params:
  seed: {default: 1, doc: "unused (the other model sources draw depth noise from it)"}
nodes:
  pose: {type: pass_through, doc: "tool-poses (unused here)"}
  truth: {type: pass_through, doc: the simulator's oriented models}
  oriented: {type: pass_through, doc: the models used downstream}
edges:
  - {from: truth.out, to: oriented.in}
