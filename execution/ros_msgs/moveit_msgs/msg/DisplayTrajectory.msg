# moveit_msgs/DisplayTrajectory as moveit_msgs 0.10 (ROS 1 melodic, what HiroNX cells run) defines
# it, what RViz's MoveIt Trajectory display replays. model_id: the robot's URDF name.
string model_id
RobotTrajectory[] trajectory
RobotState trajectory_start
