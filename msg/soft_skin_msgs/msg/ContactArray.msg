# Every flesh contact of one step (header.frame_id: the world frame).
std_msgs/Header header
Contact[] contacts
