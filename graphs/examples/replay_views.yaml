name: replay_views
description: >
  Turns a recording of record_views.yaml into hand-frame point clouds and OMS-EGI features:
  `affordflow replay RUN/views.mcap graphs/examples/replay_views.yaml --fast`. With --fast the
  source waits for the graph (lock-step), so features.csv is identical on every replay and equal
  to the live run's.
params:
  recording: {default: views.mcap, doc: "MCAP recording (replay sets it to its FILE argument)"}
nodes:
  source:
    type: mcap_source
    params: {path: "${recording}", views: [/views/view]}
  to_cloud: {type: depth_to_hand_cloud}
  omsegi: {type: omsegi, params: {preset: BALAN}}
  rows: {type: feature_to_record}
  table: {type: csv_sink, params: {path: features.csv}}
  clouds: {type: cloud_file_sink, params: {directory: clouds}}
edges:
  - {from: source.view0, to: to_cloud.view}
  - {from: to_cloud.cloud, to: omsegi.cloud}
  - {from: to_cloud.cloud, to: clouds.cloud}
  - {from: omsegi.features, to: rows.features}
  - {from: rows.record, to: table.record}
