name: drag_affordances
description: >
  The thesis's main experiment (thesis 6.4) end to end in simulation, with perception in the
  loop by default: 50 tools x 3 grasps x 4 trials x 8 drag directions gathered in the ODE
  simulator, each drag aimed with the tooltip the robot estimates and its effect measured from
  the head camera's views of the object before and after; OMS-EGI of each trial's view
  of the oriented model the robot perceives (the known canonical model posed by pose estimation
  from a simulated depth view, turned slightly per trial as each trial perceives the tool anew)
  in the three presets (BALAN, EGI, OCCUP), with 30 augmented vectors per tool-pose and preset
  in the tool-pose SOM's training (the thesis's setting); the parallel SOMs + GRNN evaluated over
  RAND, 1OUT and LOFO (leave one family out) splits beside the shuffled-pairing baseline; action
  selection with the 1OUT models executed in the simulator; report.md, results.json and
  pictures in the run directory. models=truth runs it on the simulator's exact models instead.
params:
  seed: {default: 1, doc: seed of every random draw (simulation and learning)}
  tools: {default: procedural, doc: "the tool set: procedural (the built-in library) or thesis (the thesis's own meshes from thesis_tools, held as its simulator held them, with its names and families)"}
  thesis_tools: {default: ../../../shared/data/thesis-tools, doc: "the thesis's tool set (a folder with meshes/*.x), relative to this file; read only with tools=thesis"}
  tilt: {default: 0.0, doc: "grasp tilt about the hand's Z, degrees (the thesis's simulator: 45); the wrist turns it back for actions, so it changes what the robot perceives, not the effects"}
  trials: {default: 4, doc: drag trials per tool-pose and direction}
  executor: {default: local, doc: "where the drags run: local (in this process) or dds (simulator servers started with affordflow sim serve; domain from --dds-domain); the same records either way"}
  runs: {default: 50, doc: RAND splits}
  epochs: {default: 100, doc: batch epochs of both SOMs}
  samples: {default: 30, doc: augmented OMS-EGI vectors per tool-pose and preset}
  observation_deg: {default: 3.0, doc: "per-trial observation noise: each trial's features are of the oriented model rotated by up to this many degrees about each hand axis (0 = one feature vector per tool-pose)"}
  augmentation: {default: true, doc: "train the tool-pose SOM on the augmented vectors too (the thesis's setting; it helps on perceived models and lowers every figure on the simulator's exact ones, see docs/experiments.md)"}
  effect: {default: seen_effect_m, doc: "the effect the dataset learns from: seen_effect_m (the object's displacement as the head camera's depth views before and after each drag show it, what the robot perceives) or effect_m (the simulator's true displacement); drag_trials.csv has both and effect_error_mm between them"}
  threads: {default: 0, doc: "learning threads (0 = all cores)"}
  models: {default: estimated, doc: "the oriented models the features are computed on and the tooltip the drags aim: estimated (pose estimation of the known canonical model from simulated depth views, what the robot perceives), reconstructed (merged from five depth views, no model of the tool) or truth (the simulator's exact model and tooltip); see graphs/experiments/models/"}
include:
  - {file: "models/${models}.yaml", as: model, params: {seed: "${seed}"}}
nodes:
  poses:
    type: sim_tool_poses
    params: {phis: [-90, 0, 90], library: "${tools}", thesis_dir: "${thesis_tools}", tilt: "${tilt}"}
  drag:
    type: sim_action_trials
    params: {action: drag, trials: "${trials}", seed: "${seed}", executor: "${executor}", observe: true}
  trials_table:
    type: csv_sink
    params: {path: drag_trials.csv}
  balan:
    type: omsegi_augment
    params: {preset: BALAN, samples: "${trials}", max_deg: "${observation_deg}", seed: "${seed}", stream: 1}
  egi:
    type: omsegi_augment
    params: {preset: EGI, samples: "${trials}", max_deg: "${observation_deg}", seed: "${seed}", stream: 1}
  occup:
    type: omsegi_augment
    params: {preset: OCCUP, samples: "${trials}", max_deg: "${observation_deg}", seed: "${seed}", stream: 1}
  balan_aug:
    type: omsegi_augment
    params: {preset: BALAN, samples: "${samples}", seed: "${seed}"}
  egi_aug:
    type: omsegi_augment
    params: {preset: EGI, samples: "${samples}", seed: "${seed}"}
  occup_aug:
    type: omsegi_augment
    params: {preset: OCCUP, samples: "${samples}", seed: "${seed}"}
  dataset:
    type: assemble_dataset
    params: {effect_column: "${effect}"}
  save:
    type: dataset_sink
    params: {path: dataset}
  learn:
    type: learn_affordances
    params:
      method: som-grnn
      features: [BALAN, EGI, OCCUP]
      splits: [RAND, 1OUT, LOFO]
      runs: "${runs}"
      epochs: "${epochs}"
      augmentation: "${augmentation}"
      seed: "${seed}"
      executor: sim
      threads: "${threads}"
      results: results.json
      report: .
      models: models
      title: "Drag affordances of 50 simulated tools (thesis 6.4)"
      setup: ["tools=${tools}", "models=${models}", "effect=${effect}", "tilt=${tilt}", "observation_deg=${observation_deg}"]
edges:
  - {from: poses.pose, to: model.pose}
  - {from: poses.oriented, to: model.truth}
  - {from: poses.pose, to: drag.pose}
  - {from: model.tooltip, to: drag.aim}
  - {from: model.tooltip, to: dataset.aim}
  - {from: drag.trials, to: trials_table.record}
  - {from: model.oriented, to: balan.cloud}
  - {from: model.oriented, to: egi.cloud}
  - {from: model.oriented, to: occup.cloud}
  - {from: model.oriented, to: balan_aug.cloud}
  - {from: model.oriented, to: egi_aug.cloud}
  - {from: model.oriented, to: occup_aug.cloud}
  - {from: poses.pose, to: dataset.pose}
  - {from: drag.trials, to: dataset.trials}
  - {from: balan.features, to: dataset.features}
  - {from: egi.features, to: dataset.features}
  - {from: occup.features, to: dataset.features}
  - {from: balan_aug.features, to: dataset.augmented}
  - {from: egi_aug.features, to: dataset.augmented}
  - {from: occup_aug.features, to: dataset.augmented}
  - {from: dataset.dataset, to: save.dataset}
  - {from: dataset.dataset, to: learn.dataset}
