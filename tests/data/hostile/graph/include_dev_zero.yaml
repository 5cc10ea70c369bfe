name: x
include:
  - {file: /dev/zero, as: z}
nodes: {}
