# object_recognition_msgs/ObjectType: needed only because moveit_msgs/CollisionObject names it.
string key
string db
