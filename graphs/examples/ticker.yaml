name: ticker
description: >
  A paced counter through a pass-through into a CSV file: the smallest streaming graph.
  With count 0 it runs until SIGINT/SIGTERM and still flushes the table on the way out.
params:
  count: {default: 20, doc: number of ticks (0 = until stopped)}
  period_s: {default: 0.05, doc: seconds between ticks}
nodes:
  tick:
    type: counter
    params: {count: "${count}", period_s: "${period_s}", realtime: true}
  pass:
    type: pass_through
  table:
    type: csv_sink
    params: {path: ticks.csv}
edges:
  - {from: tick.record, to: pass.in}
  - {from: pass.out, to: table.record}
