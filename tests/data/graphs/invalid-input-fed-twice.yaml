nodes:
  a: {type: counter}
  b: {type: counter}
  table: {type: csv_sink}
edges:
  - {from: a.record, to: table.record}
  - {from: b.record, to: table.record}
