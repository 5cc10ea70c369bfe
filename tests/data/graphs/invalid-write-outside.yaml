# Written paths stay inside the run directory: `..` and absolute paths are errors unless the run
# allows the directory (--allow-write DIR).
nodes:
  count: {type: counter, params: {count: 3}}
  up: {type: csv_sink, params: {path: ../../../../tmp/affordflow-escape.csv}}
  absolute: {type: csv_sink, params: {path: /tmp/affordflow-escape.csv}}
  inside: {type: csv_sink, params: {path: sub/../counts.csv}}
edges:
  - {from: count.record, to: up.record}
  - {from: count.record, to: absolute.record}
  - {from: count.record, to: inside.record}
