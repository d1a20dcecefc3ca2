ros:
  actions:
    rarm: "rarm controller/follow"
