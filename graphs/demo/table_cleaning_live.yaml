name: table_cleaning_live
description: >
  table_cleaning.yaml with its scene streamed while it runs: the first `stream_episodes`
  episodes of every policy as ROS 2 visualization_msgs/MarkerArray on the DDS topic `topic`
  (frame robot; RViz or Foxglove show it, e.g. `ros2 topic echo /affordflow/table_scene`, with
  AFFORDFLOW_DDS_PROFILE=network to reach another machine) and recorded into table_scene.mcap
  beside the results, for replay in a viewer.
params:
  model: {default: ../../runs/drag_affordances/models/BALAN, doc: "saved drag model directory, relative to this file (see table_cleaning.yaml)"}
  policies: {default: [selection, handover, random_action, oracle], doc: "policies compared on the same scenes"}
  episodes: {default: 50, doc: scenes}
  seed: {default: 1, doc: "seed of the scenes, perception noise, handovers and actuation"}
  stream_episodes: {default: 3, doc: "episodes of each policy streamed"}
  executor: {default: local, doc: "local, or dds (simulator servers)"}
  topic: {default: /affordflow/table_scene, doc: "ROS 2 topic of the markers"}
  subscribers: {default: 0, doc: "wait for this many subscribers before the first message (a viewer that must see the first episode from its start)"}
include:
  - file: table_cleaning.yaml
    as: demo
    params: {model: "${model}", policies: "${policies}", episodes: "${episodes}", seed: "${seed}", stream_episodes: "${stream_episodes}", executor: "${executor}"}
nodes:
  publish: {type: dds_publish, params: {topic: "${topic}", type: MarkerArray, history: keep_all, wait_for_subscribers: "${subscribers}", wait_timeout_s: 60}}
  record: {type: mcap_record, params: {path: table_scene.mcap, topics: ["${topic}"]}}
edges:
  - {from: demo.scene, to: publish.in}
  - {from: demo.scene, to: record.in0}
