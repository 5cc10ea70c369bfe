name: record_views
description: >
  Simulated depth views of tools held in the hand (five exploration views per tool-pose),
  recorded into views.mcap (channels /views/view: CameraView with depth, labels, colour,
  intrinsics and poses; /views/depth: the depth frames as sensor_msgs/Image), and, live, turned
  into hand-frame clouds and OMS-EGI features (features.csv). replay_views.yaml computes the same
  features from the recording.
params:
  tools: {default: [rake2, hook5], doc: built-in tool names}
  seed: {default: 1, doc: base seed of the depth noise}
  recording: {default: views.mcap, doc: "MCAP file written into the run directory"}
nodes:
  poses: {type: sim_tool_poses, params: {tools: "${tools}", phis: [0]}}
  camera: {type: sim_camera_views, params: {seed: "${seed}"}}
  record:
    type: mcap_record
    params: {path: "${recording}", topics: [/views/view, /views/depth]}
  to_cloud: {type: depth_to_hand_cloud}
  omsegi: {type: omsegi, params: {preset: BALAN}}
  rows: {type: feature_to_record}
  table: {type: csv_sink, params: {path: features.csv}}
edges:
  - {from: poses.pose, to: camera.pose}
  - {from: camera.view, to: record.in0}
  - {from: camera.depth, to: record.in1}
  - {from: camera.view, to: to_cloud.view}
  - {from: to_cloud.cloud, to: omsegi.cloud}
  - {from: omsegi.features, to: rows.features}
  - {from: rows.record, to: table.record}
