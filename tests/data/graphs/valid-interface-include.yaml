# Wires an included sub-graph through its interface: edges to AS.input and from AS.output.
name: interface_include
include:
  - {file: valid-interface.yaml, as: sc, params: {factor: 3.0}}
nodes:
  src: {type: cloud_file_source, params: {path: missing.pcd, frame: hand}}
  stats: {type: cloud_stats}
  table: {type: csv_sink, params: {path: stats.csv}}
  sc_table: {type: csv_sink, params: {path: sc_stats.csv}}
edges:
  - {from: src.cloud, to: sc.cloud}
  - {from: sc.cropped, to: stats.in}
  - {from: stats.stats, to: table.record}
  - {from: sc.stats, to: sc_table.record}
