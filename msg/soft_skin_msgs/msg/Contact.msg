# One contact of soft_skin's flesh, as the body named first feels it.
# body/link: the coated body (scene name) and its URDF link.
# other_body/other_link: the other body and link, or the obstacle's id and "" for a rigid obstacle.
string body
string link
string other_body
string other_link
# Where the contact is (world frame, m), the unit normal pushing `body` out of the other side,
# how deep the flesh went in (m), and the force `body` receives there (N).
geometry_msgs/Point position
geometry_msgs/Vector3 normal
float64 depth
geometry_msgs/Vector3 force
