nodes:
  count: {type: counter, parms: {count: 3}}
  table: {type: csv_sink}
edge:
  - {from: count.record, to: table.record}
