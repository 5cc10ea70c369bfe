name: recognize_tool
description: >
  Tool recognition against the simulator's truth (thesis 7 and 8.2: the robot must know which
  tool it was handed before it loads that tool's model): the 50 tools of the default library
  and 10 tools outside it (flat_top0..4, star0..4) are each held in `grasps` random grasps (phi
  uniform in -90..90 deg, delta in -2..2 cm, drawn from `seed`; the recognizer's training
  grasps come from another seed) and shown to the simulated depth camera in one exploration
  view drawn at random among `views` (0..3; view 4 pitches the wrist towards the camera and
  leaves most of the tool out of the segmented blob); recognize_tool (known set: the default library)
  names the tool, its grasp and a confidence, or reports it unknown. Writes results.csv,
  recognition.json, recognition.md (per family) and confusion/*.csv (families, and true x
  recognised tool per family).
params:
  grasps: {default: 12, doc: random grasps per tool}
  seed: {default: 7, doc: "seed of the test grasps, the chosen views and the depth noise"}
  tools:
    default: [rake0, rake1, rake2, rake3, rake4, rake5, rake6, rake7, rake8, rake9, hoe0, hoe1, hoe2, hoe3, hoe4, hoe5, hoe6, hoe7, hoe8, hoe9, hook0, hook1, hook2, hook3, hook4, hook5, hook6, hook7, hook8, hook9, shovel0, shovel1, shovel2, shovel3, shovel4, shovel5, shovel6, shovel7, shovel8, shovel9, stick0, stick1, stick2, stick3, stick4, stick5, stick6, stick7, stick8, stick9, flat_top0, flat_top1, flat_top2, flat_top3, flat_top4, star0, star1, star2, star3, star4]
    doc: the tools shown to the camera (known or not)
  known: {default: [], doc: "the known tools; empty = the 50 of the default library"}
  training_views: {default: 64, doc: rendered training views per known tool}
  views: {default: [0], doc: "exploration views the one view of each case is drawn from (0..3)"}
nodes:
  poses:
    type: sim_tool_poses
    params: {tools: "${tools}", random_grasps: "${grasps}", phi_range: [-90, 90],
             delta_range: [-2, 2], seed: "${seed}"}
  camera: {type: sim_camera_views, params: {views: "${views}", choose: 1, seed: "${seed}"}}
  recognize: {type: recognize_tool, params: {known: "${known}", training_views: "${training_views}"}}
  report: {type: recognition_report}
  results: {type: csv_sink, params: {path: results.csv}}
  summary: {type: csv_sink, params: {path: summary.csv}}
edges:
  - {from: poses.pose, to: camera.pose}
  - {from: camera.view, to: recognize.view}
  - {from: recognize.result, to: results.record}
  - {from: poses.pose, to: report.pose}
  - {from: recognize.result, to: report.result}
  - {from: recognize.known, to: report.known}
  - {from: report.summary, to: summary.record}
