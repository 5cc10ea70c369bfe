# Wiring mistakes against a sub-graph's interface.
include:
  - {file: valid-interface.yaml, as: sc}
nodes:
  count: {type: counter}
  stats: {type: cloud_stats}
  table: {type: csv_sink, params: {path: t.csv}}
  table2: {type: csv_sink, params: {path: t2.csv}}
edges:
  - {from: count.record, to: sc.clod}
  - {from: count.record, to: sc/scale.in}
  - {from: sc.cropped, to: stats.in}
  - {from: stats.stats, to: table.record}
  - {from: sc.stat, to: table2.record}
