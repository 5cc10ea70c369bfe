nodes:
  first: {type: pass_through}
  second: {type: pass_through}
  third: {type: pass_through}
edges:
  - {from: first.out, to: second.in}
  - {from: second.out, to: third.in}
  - {from: third.out, to: first.in}
