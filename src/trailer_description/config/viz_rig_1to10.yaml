# scripts/viz_markers.py for the 1:10 rig model (loaded by launch/visualize.launch).
Y_ref: 0.0           # reference lane centre [m]
lane_width: 0.35     # [m]
lane_length: 10.0    # [m]
line_width: 0.005    # [m]
path_spacing: 0.005  # [m]
max_path_points: 20000
text_height: 0.05    # [m]
text_x: 0.0          # text position in base_link (beside the car) [m]
text_y: 0.25         # [m]
text_z: 0.25         # [m]
publish_period: 0.1  # [s] of state time
