# The smallest useful graph: a counter feeding a CSV file.
nodes:
  count: {type: counter, params: {count: 3}}
  table: {type: csv_sink, params: {path: counts.csv}}
edges:
  - {from: count.record, to: table.record}
