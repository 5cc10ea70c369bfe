params:
  factor: 2.0
nodes:
  src: {type: cloud_file_source, params: {path: clouds}}
  scale: {type: scale_cloud, params: {factor: "${facter}"}}
edges:
  - {from: src.cloud, to: scale.in}
