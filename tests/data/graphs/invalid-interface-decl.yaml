# Mistakes in declaring an interface.
inputs:
  cloud: {type: PointClod, to: scale.in}
  records: {type: Record, to: scale.in}
  nothing: {type: Record}
  frames: {type: PointCloud, frame: tool, to: [crop.in, nobody.in]}
outputs:
  stats: {type: PointCloud, from: stats.stats}
  gone: {type: Record, from: stats.nope}
  where: {type: Record, doc: no source}
nodes:
  scale: {type: scale_cloud}
  crop: {type: crop_box, params: {max: [0.3, 0.0, 0.2]}}
  stats: {type: cloud_stats}
edges:
  - {from: crop.out, to: stats.in}
