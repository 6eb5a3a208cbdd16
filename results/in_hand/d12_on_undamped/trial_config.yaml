pipeline:
  execution:
    tracker:
      icp_damping: 0.0
