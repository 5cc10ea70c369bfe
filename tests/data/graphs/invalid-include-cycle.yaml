include:
  - {file: include-cycle-b.yaml, as: b}
nodes:
  count: {type: counter}
