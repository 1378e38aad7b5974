# The net contact wrench on one link: force (N) and torque (N·m) about the link frame's origin,
# both in the enclosing message's frame.
string body
string link
geometry_msgs/Wrench wrench
