pipeline:
  grasps:
    fingers:
      push_margin: 0.006
