name: table_cleaning
description: >
  The table-cleaning behaviour of the thesis's chapter 7 with tool selection (its 8.2), in the
  simulator: seeded scenes of 3-6 objects over the workspace zones; the robot observes the table
  (head-camera frames fused into an OctoMap), takes what its hand reaches, pushes what is just
  on the wrong side, drags far objects closer with a tool, and asks for help with what nothing
  reaches. Tool affordances come from a saved drag model (`model`, e.g. RUN/models/BALAN of
  drag_affordances.yaml) applied to the tool the robot perceives. The policies run on the same
  scenes: selection (asks for the rack's best predicted tool-pose), handover (a random tool,
  another when useless), random_action (a random tool, random drags), oracle (the best simulated
  tool-pose and drag). Writes results.json, report.md, timings.json, steps.csv and pictures/.
params:
  model: {default: ../../runs/drag_affordances/models/BALAN, doc: "saved drag model directory (model.json) relative to this file: by default the BALAN model of `affordflow run graphs/experiments/drag_affordances.yaml --out runs/drag_affordances`"}
  policies: {default: [selection, handover, random_action, oracle], doc: "policies compared on the same scenes"}
  episodes: {default: 50, doc: "scenes"}
  seed: {default: 1, doc: "seed of the scenes, perception noise, handovers and actuation"}
  min_objects: {default: 3, doc: fewest objects per scene}
  max_objects: {default: 6, doc: most objects per scene}
  rack: {default: [rake0, hoe0, hook0, shovel0, stick0], doc: "the tools on the rack"}
  stream_episodes: {default: 3, doc: "episodes of each policy sent as markers on the `scene` output"}
  executor: {default: local, doc: "where pushes and drags run: local, or dds (simulator servers: affordflow sim serve; the same results)"}
  scene: {default: [], doc: "a fixed scene for every episode: [shape (0 cube, 1 box, 2 cylinder), x, y, yaw_deg, sx, sy, sz] per object, metres in the robot frame"}
outputs:
  scene: {type: MarkerArray, frame: robot, from: clean.scene, doc: "the first episodes of each policy as markers (table_cleaning_live.yaml streams them on DDS and records them)"}
nodes:
  clean:
    type: table_cleaning
    params: {model: "${model}", policies: "${policies}", episodes: "${episodes}", seed: "${seed}", min_objects: "${min_objects}", max_objects: "${max_objects}", rack: "${rack}", scene: "${scene}", stream_episodes: "${stream_episodes}", executor: "${executor}"}
  report: {type: table_cleaning_report}
  steps: {type: csv_sink, params: {path: steps.csv}}
edges:
  - {from: clean.episodes, to: report.episodes}
  - {from: clean.steps, to: steps.record}
