#!/usr/bin/python3
"""Stand-in for trailer_control/trailer_controller in the rig rostests: eq. (15),
delta = -(P_psi1 psi1 + P_psi2 psi2 + P_Y Y), answered for every state message.
Private parameters P_Y, P_psi1, P_psi2 (defaults: config/rig_gains.yaml values)."""
import rospy
from trailer_msgs.msg import CarTrailerState, SteeringCommand


def main():
    rospy.init_node("eq15_steering")
    PY = rospy.get_param("~P_Y", -10.0)
    P1 = rospy.get_param("~P_psi1", 8.0)
    P2 = rospy.get_param("~P_psi2", 10.0)
    pub = rospy.Publisher("steering_cmd", SteeringCommand, queue_size=10, tcp_nodelay=True)

    def on_state(s):
        c = SteeringCommand()
        c.header.stamp = rospy.Time.now()
        c.header.frame_id = "base_link"
        c.steering_angle = -(P1 * s.psi1 + P2 * s.psi2 + PY * s.Y)
        c.state_stamp = s.header.stamp
        pub.publish(c)

    rospy.Subscriber("state", CarTrailerState, on_state, queue_size=10, tcp_nodelay=True)
    rospy.spin()


if __name__ == "__main__":
    main()
