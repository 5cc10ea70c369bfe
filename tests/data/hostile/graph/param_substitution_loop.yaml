name: x
params:
  a: {default: '${b}'}
  b: {default: '${a}'}
nodes:
  s: {type: counter, params: {count: '${a}'}}
