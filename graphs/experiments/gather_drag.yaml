name: gather_drag
description: >
  The thesis's drag data set (thesis 6.4): 50 tools x 3 grasps (phi -90, 0, 90) x 4 trials x
  8 directions (0..315 deg) = 4800 drags in the ODE simulator, written to drag_trials.csv.
params:
  seed: {default: 1, doc: base seed of every action}
  trials: {default: 4, doc: trials per tool-pose and direction}
  executor: {default: local, doc: "where the drags run: local (in this process) or dds (simulator servers started with affordflow sim serve; domain from --dds-domain); the same records either way"}
nodes:
  poses:
    type: sim_tool_poses
    params: {phis: [-90, 0, 90]}
  drag:
    type: sim_action_trials
    params: {action: drag, trials: "${trials}", seed: "${seed}", executor: "${executor}"}
  table:
    type: csv_sink
    params: {path: drag_trials.csv}
edges:
  - {from: poses.pose, to: drag.pose}
  - {from: drag.trials, to: table.record}
