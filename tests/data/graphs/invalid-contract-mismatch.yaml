nodes:
  src: {type: cloud_file_source, params: {path: clouds, frame: camera}}
  crop: {type: crop_box}
edges:
  - {from: src.cloud, to: crop.in}
