loads:
  force_window: 0.5
  impact_window: 0.1
