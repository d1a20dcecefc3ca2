ros:
  actions:
    rleg: /rleg_controller/follow_joint_trajectory_action
