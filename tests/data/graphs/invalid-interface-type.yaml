# What feeds an interface input must be what it declares.
include:
  - {file: valid-interface.yaml, as: sc}
nodes:
  count: {type: counter}
  table: {type: csv_sink, params: {path: t.csv}}
edges:
  - {from: count.record, to: sc.cloud}
  - {from: sc.stats, to: table.record}
