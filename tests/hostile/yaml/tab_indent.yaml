release:
	height: 15
