name: perceive_and_predict
description: >
  The robot's loop from a tool in the hand to the action it would choose (thesis 7): each
  tool-pose is shown to the simulated depth camera from the five exploration views;
  recognize_tool names the tool among the known ones and estimates its grasp from the first
  usable view (an unknown tool is reconstructed from all five views instead); the oriented
  model the robot perceives gets the OMS-EGI of `turns` copies turned a little; a saved model
  (`model`, e.g. RUN/models/BALAN of drag_affordances.yaml) predicts the effect of every action
  from each, and their mean gives the best one. Beside it the
  same model predicts from the true oriented model (no perception). Every action is executed in
  the simulator (`trials` drags per action, seed `seed`), and the report compares the effect
  the predicted best action reaches with the truly best action's. Writes predictions.csv,
  recognition.csv, prediction.json, prediction.md and pictures/ (one per tool-pose).
params:
  model: {default: ../../runs/drag_affordances/models/BALAN, doc: "saved model directory (model.json) relative to this file: by default the BALAN model of `affordflow run graphs/experiments/drag_affordances.yaml --out runs/drag_affordances`"}
  preset: {default: BALAN, doc: "the model's OMS-EGI preset (BALAN, EGI or OCCUP)"}
  tools: {default: [], doc: "built-in tools shown to the robot; empty = the 50 of the default library"}
  known: {default: [], doc: "the tools the robot knows; empty = the 50 of the default library"}
  phis: {default: [-90, 0, 90], doc: "grasp orientations, degrees"}
  trials: {default: 4, doc: drags per tool-pose and action}
  seed: {default: 2, doc: "seed of the depth noise and the executed drags (the main experiment gathers with 1)"}
  training_views: {default: 64, doc: rendered training views per known tool}
  turns: {default: 16, doc: "the prediction is the mean of the model's predictions for this many turns of the oriented model (within turn_deg about each hand axis), as the main experiment's trials each perceive the tool turned a little"}
  turn_deg: {default: 3, doc: "largest turn, degrees (the main experiment's observation_deg); 0 predicts from the oriented model as it is"}
nodes:
  poses: {type: sim_tool_poses, params: {tools: "${tools}", phis: "${phis}"}}
  camera: {type: sim_camera_views, params: {views: [0, 1, 2, 3, 4], seed: "${seed}"}}
  recognize:
    type: recognize_tool
    params: {known: "${known}", training_views: "${training_views}", views_per_pose: 5, unknown: reconstruct}
  features: {type: omsegi_augment, params: {preset: "${preset}", samples: "${turns}", max_deg: "${turn_deg}", seed: "${seed}"}}
  predict: {type: predict_affordance, params: {model: "${model}", average: "${turns}"}}
  true_features: {type: omsegi_augment, params: {preset: "${preset}", samples: "${turns}", max_deg: "${turn_deg}", seed: "${seed}"}}
  true_predict: {type: predict_affordance, params: {model: "${model}", average: "${turns}"}}
  drag: {type: sim_action_trials, params: {action: drag, trials: "${trials}", seed: "${seed}"}}
  report: {type: affordance_prediction_report}
  predictions: {type: csv_sink, params: {path: predictions.csv}}
  recognition: {type: csv_sink, params: {path: recognition.csv}}
edges:
  - {from: poses.pose, to: camera.pose}
  - {from: camera.view, to: recognize.view}
  - {from: recognize.oriented, to: features.cloud}
  - {from: features.features, to: predict.features}
  - {from: poses.oriented, to: true_features.cloud}
  - {from: true_features.features, to: true_predict.features}
  - {from: poses.pose, to: drag.pose}
  - {from: poses.pose, to: report.pose}
  - {from: drag.trials, to: report.trials}
  - {from: predict.prediction, to: report.perceived}
  - {from: true_predict.prediction, to: report.truth}
  - {from: recognize.result, to: report.recognition}
  - {from: recognize.result, to: recognition.record}
  - {from: report.table, to: predictions.record}
