# Sub-graph used by valid-params-and-include.yaml: one cloud source.
params:
  file: missing.pcd
nodes:
  src: {type: cloud_file_source, params: {path: "${file}", frame: hand}}
