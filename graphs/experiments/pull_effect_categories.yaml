name: pull_effect_categories
description: >
  The thesis's first learning architecture (thesis 6.2): 7 tools x 3 grasps pulled
  at 11 lateral offsets (alpha -5..5 cm), several trials each, in the simulator; the 75 2D shape
  features of each tool-pose's silhouette (simulated depth view 0, segmented); K-means effect
  categories chosen by Davies-Bouldin, one-vs-all RBF SVMs from the scaled 2D features to the
  category; RAND and 1OUT beside the shuffled-label baseline; action selection with the 1OUT
  models executed in the simulator; report.md and results.json.
params:
  seed: {default: 1, doc: seed of every random draw}
  tools: {default: procedural, doc: "the tool set: procedural (the built-in library) or thesis (the thesis's own meshes from thesis_tools, held as its simulator held them, with its names and families)"}
  thesis_tools: {default: ../../../shared/data/thesis-tools, doc: "the thesis's tool set (a folder with meshes/*.x), relative to this file; read only with tools=thesis"}
  tilt: {default: 0.0, doc: "grasp tilt about the hand's Z, degrees (the thesis's simulator: 45); the wrist turns it back for actions, so it changes what the robot perceives, not the effects"}
  trials: {default: 8, doc: pull trials per tool-pose and offset}
  runs: {default: 20, doc: RAND splits}
nodes:
  poses:
    type: sim_tool_poses
    params:
      families: [rake, hoe, hook, shovel, stick, flat_top, star]
      per_family: 1
      library: "${tools}"
      thesis_dir: "${thesis_tools}"
      tilt: "${tilt}"
      phis: [-90, 0, 90]
  pull:
    type: sim_action_trials
    params: {action: pull, trials: "${trials}", seed: "${seed}"}
  views:
    type: sim_camera_views
    params: {views: [0], seed: "${seed}"}
  segment:
    type: depth_to_hand_cloud
  shape:
    type: shape2d
  dataset:
    type: assemble_dataset
    params: {timestamp_stride: 16}
  save:
    type: dataset_sink
    params: {path: dataset}
  learn:
    type: learn_affordances
    params:
      method: effect-categories
      features: [SHAPE2D]
      splits: [RAND, 1OUT]
      runs: "${runs}"
      seed: "${seed}"
      executor: sim
      threads: 0
      results: results.json
      report: .
      title: "Pull affordances by effect categories and 2D shape features (thesis 6.2)"
edges:
  - {from: poses.pose, to: pull.pose}
  - {from: poses.pose, to: views.pose}
  - {from: views.view, to: segment.view}
  - {from: segment.mask, to: shape.mask}
  - {from: poses.pose, to: dataset.pose}
  - {from: pull.trials, to: dataset.trials}
  - {from: shape.features, to: dataset.features}
  - {from: dataset.dataset, to: save.dataset}
  - {from: dataset.dataset, to: learn.dataset}
