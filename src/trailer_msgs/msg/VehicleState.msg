# State of the single-track vehicle of paper 003 eq. (1). SI units, angles in rad.
Header header        # stamp: plant time; frame_id: odom
float64 v            # lateral speed of the centre of gravity, vehicle frame [m/s]
float64 r            # yaw rate [rad/s]
float64 beta         # body side-slip angle atan(v/u) [rad]
float64 a_y          # lateral acceleration dv/dt + u r [m/s^2]
float64 delta        # steering angle [rad]
float64 u            # longitudinal speed [m/s]
float64 M_z          # yaw moment applied by the stability controller [N m]
