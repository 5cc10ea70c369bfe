name: x
include:
  - {file: include_self.yaml, as: z}
nodes: {}
