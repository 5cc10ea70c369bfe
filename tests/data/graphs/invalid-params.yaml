# Every parameter error of this file is reported, not just the first.
nodes:
  count: {type: counter, params: {count: many, period_s: -1.0, colour: red}}
  crop: {type: crop_box, params: {min: [0.0, 0.0], max: [1, 2, x]}}
  sink: {type: cloud_file_sink, params: {format: obj}}
  src: {type: cloud_file_source}
edges:
  - {from: src.cloud, to: crop.in}
  - {from: crop.out, to: sink.cloud}
