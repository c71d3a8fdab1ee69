controller:
  latch_in: 20
  latch_out: 10
