release:
  height: 15
   roll: 3
