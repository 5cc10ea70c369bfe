# Part of the include-cycle golden case: includes the file that includes it.
include:
  - {file: invalid-include-cycle.yaml, as: back}
nodes:
  other: {type: counter}
