name: multi_model
description: >
  The thesis's second learning architecture (thesis 6.3): 50 tools x 9 grasps (phi
  -90, 0, 90 x delta -2, 0, 2 cm) dragged in 8 directions in the simulator; a SOM of the
  tool-poses' features with K-means categories chosen by Q = DB + 2b, one GRNN per category;
  oriented OMS-EGI BALAN (GRNN on theta) against canonical OMS-EGI BALAN + the explicit grasp
  (GRNN on theta, phi, delta), each beside its shuffled-category baseline; RAND and 1OUT;
  results_oriented.json, results_canonical.json and a report for each.
params:
  seed: {default: 1, doc: seed of every random draw}
  tools: {default: procedural, doc: "the tool set: procedural (the built-in library) or thesis (the thesis's own meshes from thesis_tools, held as its simulator held them, with its names and families)"}
  thesis_tools: {default: ../../../shared/data/thesis-tools, doc: "the thesis's tool set (a folder with meshes/*.x), relative to this file; read only with tools=thesis"}
  tilt: {default: 0.0, doc: "grasp tilt about the hand's Z, degrees (the thesis's simulator: 45); the wrist turns it back for actions, so it changes what the robot perceives, not the effects"}
  trials: {default: 1, doc: drag trials per tool-pose and direction}
  runs: {default: 20, doc: RAND splits}
nodes:
  poses:
    type: sim_tool_poses
    params:
      phis: [-90, 0, 90]
      deltas: [-2, 0, 2]
      library: "${tools}"
      thesis_dir: "${thesis_tools}"
      tilt: "${tilt}"
  drag:
    type: sim_action_trials
    params: {action: drag, trials: "${trials}", seed: "${seed}"}
  canonical:
    type: tool_canonical_cloud
  oriented_features:
    type: omsegi
    params: {preset: BALAN}
  canonical_features:
    type: omsegi_canonical
    params: {preset: BALAN}
  dataset:
    type: assemble_dataset
  save:
    type: dataset_sink
    params: {path: dataset}
  learn_oriented:
    type: learn_affordances
    params:
      method: multi-model
      variant: oriented
      features: [BALAN]
      splits: [RAND, 1OUT]
      runs: "${runs}"
      som_rows: 8
      som_cols: 10
      seed: "${seed}"
      executor: sim
      threads: 0
      results: results_oriented.json
      report: oriented
      title: "Multi-model, oriented OMS-EGI BALAN (thesis 6.3)"
  learn_canonical:
    type: learn_affordances
    params:
      method: multi-model
      variant: canonical
      features: [BALAN]
      splits: [RAND, 1OUT]
      runs: "${runs}"
      som_rows: 8
      som_cols: 10
      seed: "${seed}"
      executor: sim
      threads: 0
      results: results_canonical.json
      report: canonical
      title: "Multi-model, canonical OMS-EGI BALAN + grasp (thesis 6.3)"
edges:
  - {from: poses.pose, to: drag.pose}
  - {from: poses.pose, to: canonical.pose}
  - {from: poses.oriented, to: oriented_features.cloud}
  - {from: canonical.model, to: canonical_features.cloud}
  - {from: poses.pose, to: dataset.pose}
  - {from: drag.trials, to: dataset.trials}
  - {from: oriented_features.features, to: dataset.features}
  - {from: canonical_features.features, to: dataset.features}
  - {from: dataset.dataset, to: save.dataset}
  - {from: dataset.dataset, to: learn_oriented.dataset}
  - {from: dataset.dataset, to: learn_canonical.dataset}
