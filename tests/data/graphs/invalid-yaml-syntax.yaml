nodes:
  count: {type: counter, params: {count: 3}
  table: {type: csv_sink}
