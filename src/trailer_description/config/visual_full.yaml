# Visual-only sizes of the full-scale car-trailer (paper 000, Table 1). SI units [m], [rad].
# The physics (masses, inertias, axle and hitch positions) come from
# trailer_dynamics/config/car_trailer_full.yaml; nothing here reaches the simulation except the
# front track, which only sets the lateral offset of the steering joints.
track: 1.5                  # car track, front and rear (steer joints at y = +-track/2) [m]
wheel_radius: 0.31          # car wheel radius [m]
wheel_width: 0.2            # car tyre width [m]
body_front_overhang: 0.8    # car body ahead of the front axle [m]
body_rear_overhang: 0.1     # car body behind the rear axle (must stay short of the hitch) [m]
body_width: 1.75            # car body width [m]
body_height: 1.2            # car body height [m]
ground_clearance: 0.2       # underside of the bodies above the ground [m]
trailer_track: 1.5          # trailer track [m]
trailer_wheel_radius: 0.25  # trailer wheel radius [m]
trailer_body_front: 0.3     # trailer body ahead of C2 (must stay behind the hitch) [m]
trailer_body_rear: 0.4      # trailer body behind the trailer axle [m]
trailer_body_width: 1.6     # trailer body width [m]
trailer_body_height: 0.9    # trailer body height [m]
drawbar_width: 0.08         # drawbar, hitch to trailer body [m]
hitch_radius: 0.05          # hitch ball [m]
steer_limit: 0.6            # steering joint limits +-[rad] (slider range; the plant clamps itself)
hitch_limit: 1.5707963267948966  # hitch joint limits +-[rad] (slider range)
