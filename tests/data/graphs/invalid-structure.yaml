nodes:
  1bad: {type: counter}
  count: {type: counter}
  count: {type: counter}
  notype: {params: {}}
  table: csv_sink
edges:
  - {from: count, to: table.record}
  - {from: count.record}
  - {from: count.record, to: nowhere.in, queue: 0}
topics:
  cloud: /affordflow/tool_cloud
