name: ÿþ
nodes: {}
