name: x
nodes:
  s: {type: counter, params: {count: 99999999999999999999999}}
