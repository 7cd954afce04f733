# Full state of the car-trailer plant, paper 000 eqs. (1)-(3), (12). SI units, angles in rad.
# Published by the simulation (trailer_dynamics) and by the rig driver (rig_driver) alike.
Header header        # stamp: plant time of this state (sim time or rig time); frame_id: odom
float64 X            # position of the car's centre of gravity C1 along the road [m]
float64 Y            # lateral position of C1 [m]
float64 psi1         # yaw angle of the car [rad]
float64 psi2         # angle of the trailer relative to the car (hitch angle) [rad]
float64 sigma1       # lateral speed of C1 in the car frame [m/s]
float64 sigma2       # yaw rate of the car [rad/s]
float64 sigma3       # yaw rate of the trailer [rad/s]
float64 delta        # steering angle applied during the step that led here [rad]
float64 V            # signed longitudinal speed of the car, V < 0 is reversing [m/s]
bool jackknifed      # true once |psi2| has exceeded the jackknife limit
