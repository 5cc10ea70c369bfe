# A sub-graph with an interface: validated alone, its input is fed from outside with the declared
# type and frame; included by valid-interface-include.yaml through it.
name: scale_and_crop
params:
  factor: 2.0
inputs:
  cloud: {type: PointCloud, frame: hand, to: [scale.in, stats.in], doc: clouds to scale and crop}
  unused: {type: Record, to: [], optional: true, doc: an input this variant ignores}
outputs:
  cropped: {type: PointCloud, frame: hand, from: crop.out, doc: the scaled clouds inside the box}
  stats: {type: Record, from: stats.stats}
nodes:
  scale: {type: scale_cloud, params: {factor: "${factor}"}}
  crop: {type: crop_box, params: {max: [0.3, 0.0, 0.2]}}
  stats: {type: cloud_stats}
edges:
  - {from: scale.out, to: crop.in}
