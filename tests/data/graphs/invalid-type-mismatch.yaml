nodes:
  count: {type: counter}
  scale: {type: scale_cloud}
edges:
  - {from: count.record, to: scale.in}
