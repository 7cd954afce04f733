# Raw readings of the 1:10 treadmill rig as its real-time controller sent them (rig link
# protocol, rig_rt/doc/protocol.md), for bags that can be re-calibrated afterwards.
Header header                  # stamp: the controller's sample time mapped to the ROS clock
uint32 sequence                # measurement packet sequence number
uint64 controller_time_us      # controller clock at the sample [us]
int32 encoder_counts           # linear encoder, lateral position Y [counts]
uint16 psi1_raw                # rotary sensor, car yaw [counts]
uint16 psi2_raw                # rotary sensor, hitch angle [counts]
int32 belt_speed_um_s          # treadmill belt speed [um/s]
uint16 servo_pulse             # servo pulse the controller applies [0.1 us]
uint16 status                  # status bits (e-stop 1, servo fault 2, armed 4, watchdog 8, ...)
uint32 last_command_sequence   # newest command the controller accepted
float64 latency                # command -> echo round trip seen with this packet [s], -1 if none
