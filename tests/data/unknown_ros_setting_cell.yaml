ros:
  action: {}
