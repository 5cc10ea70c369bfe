name: pull_effect_categories
description: >
  The thesis's first learning architecture (thesis 6.2) as the thesis ran it: 7 tools x 3
  grasps pulled at 11 lateral offsets (alpha -5..5 cm), several trials each, in the simulator,
  each pull aimed with the tooltip the robot perceives and its effect seen by the head camera;
  per trial, the tool seen anew from a slightly randomised observation pose (view 0), segmented,
  its silhouette rotated so the perceived tooltip is straight above the hand and cropped 3/4 of
  the way to it, and its 75 2D shape features; K-means effect categories chosen by
  Davies-Bouldin, one-vs-all RBF SVMs from the scaled 2D features to the category; RAND (3/4 of
  each tool-pose's trials to train), LOPO (leave one tool-pose out, the thesis's LOO) and 1OUT
  (leave one tool out) beside the shuffled-label baseline; action selection with the 1OUT models
  executed in the simulator, with the thesis's goal accuracy (object moved > 5 cm); report.md
  and results.json.
params:
  seed: {default: 1, doc: seed of every random draw}
  tools: {default: procedural, doc: "the tool set: procedural (the built-in library) or thesis (the thesis's own meshes from thesis_tools, held as its simulator held them, with its names and families)"}
  thesis_tools: {default: ../../../shared/data/thesis-tools, doc: "the thesis's tool set (a folder with meshes/*.x), relative to this file; read only with tools=thesis"}
  tilt: {default: 0.0, doc: "grasp tilt about the hand's Z, degrees (the thesis's simulator: 45); the wrist turns it back for actions, so it changes what the robot perceives, not the effects"}
  trials: {default: 8, doc: "pull trials per tool-pose and offset, each with its own view of the tool (at most 16)"}
  observation_deg: {default: 3.0, doc: "each trial's observation pose: the wrist turned by up to this many degrees about each hand axis (the thesis: slightly randomised)"}
  models: {default: estimated, doc: "where the tooltip the pulls aim and the silhouettes are rotated by comes from: estimated (pose estimation of the known model), reconstructed or truth; see graphs/experiments/models/"}
  effect: {default: seen_effect_m, doc: "the effect the dataset learns from: seen_effect_m (as the head camera sees the object) or effect_m (the simulator's true displacement)"}
  runs: {default: 20, doc: RAND splits}
include:
  - {file: "models/${models}.yaml", as: model, params: {seed: "${seed}"}}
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
    params: {action: pull, trials: "${trials}", seed: "${seed}", observe: true}
  views:
    type: sim_camera_views
    params: {views: [0], seed: "${seed}", repeat: "${trials}", jitter_deg: "${observation_deg}"}
  segment:
    type: depth_to_hand_cloud
  shape:
    type: shape2d
  dataset:
    type: assemble_dataset
    params: {timestamp_stride: 16, effect_column: "${effect}"}
  save:
    type: dataset_sink
    params: {path: dataset}
  learn:
    type: learn_affordances
    params:
      method: effect-categories
      features: [SHAPE2D]
      splits: [RAND, 1OUT, LOPO]
      runs: "${runs}"
      seed: "${seed}"
      executor: sim
      threads: 0
      results: results.json
      report: .
      title: "Pull affordances by effect categories and 2D shape features (thesis 6.2)"
      setup: ["tools=${tools}", "models=${models}", "effect=${effect}", "tilt=${tilt}", "observation_deg=${observation_deg}"]
edges:
  - {from: poses.pose, to: model.pose}
  - {from: poses.oriented, to: model.truth}
  - {from: model.tooltip, to: pull.aim}
  - {from: model.tooltip, to: dataset.aim}
  - {from: model.tooltip, to: views.aim}
  - {from: views.anchors, to: shape.anchors}
  - {from: poses.pose, to: pull.pose}
  - {from: poses.pose, to: views.pose}
  - {from: views.view, to: segment.view}
  - {from: segment.mask, to: shape.mask}
  - {from: poses.pose, to: dataset.pose}
  - {from: pull.trials, to: dataset.trials}
  - {from: shape.features, to: dataset.features}
  - {from: dataset.dataset, to: save.dataset}
  - {from: dataset.dataset, to: learn.dataset}
