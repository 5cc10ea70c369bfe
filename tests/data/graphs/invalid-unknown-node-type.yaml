nodes:
  count: {type: countr}
  table: {type: csv_sink}
edges:
  - {from: count.record, to: table.record}
