# control_msgs/JointTolerance (ROS 1): how far a joint may be from its set point; 0 is the
# server's default, negative is no limit.
string name
float64 position
float64 velocity
float64 acceleration
