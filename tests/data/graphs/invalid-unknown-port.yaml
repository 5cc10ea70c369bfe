nodes:
  count: {type: counter}
  table: {type: csv_sink}
edges:
  - {from: count.cout, to: table.record}
  - {from: table.record, to: count.record}
