# The net contact wrench of every link in contact, one step (header.frame_id: the world frame).
std_msgs/Header header
LinkWrench[] wrenches
