pipeline:
  planning:
    max_release_height: 0.03
