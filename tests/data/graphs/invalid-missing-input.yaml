nodes:
  count: {type: counter}
  stats: {type: cloud_stats}
  table: {type: csv_sink}
edges:
  - {from: count.record, to: table.record}
