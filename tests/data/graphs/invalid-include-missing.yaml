include:
  - {file: no-such-subgraph.yaml, as: sub}
nodes:
  count: {type: counter}
