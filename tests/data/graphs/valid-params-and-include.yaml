name: params_and_include
description: graph parameters, substitution and an included sub-graph
params:
  factor: {default: 2.0, doc: scale applied to every cloud}
  box_max: [0.35, 0.0, 0.15]
include:
  - file: include-load.yaml
    as: load
    params: {file: ../clouds/not_there.pcd}
nodes:
  scale: {type: scale_cloud, params: {factor: "${factor}"}}
  crop: {type: crop_box, params: {max: "${box_max}"}}
  stats: {type: cloud_stats}
  table: {type: csv_sink, params: {path: "stats_x${factor}.csv"}}
edges:
  - {from: load/src.cloud, to: scale.in}
  - {from: scale.out, to: crop.in}
  - {from: crop.out, to: stats.in}
  - {from: stats.stats, to: table.record, queue: 4, policy: block}
