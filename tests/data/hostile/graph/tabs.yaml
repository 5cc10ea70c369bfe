name: x
nodes:
	src: {type: counter}
