# The twin's services at a glance, for control panels.
std_msgs/Header header
# manual or auto
string mode
# idle, manual, following, blocked or arrived
string state
# the destination being driven to, empty when none
string destination
# forward speed and turn rate commanded last, m/s and rad/s
float64 linear
float64 angular
# the last event, as in /rosout
string last_event
