# scripts/viz_markers.py for the full-scale car-trailer (loaded by launch/visualize.launch).
Y_ref: 0.0           # reference lane centre [m]
lane_width: 3.5      # [m]
lane_length: 100.0   # [m]
line_width: 0.05     # [m]
path_spacing: 0.05   # [m]
max_path_points: 20000
text_height: 0.5     # [m]
text_x: 0.0          # text position in base_link (beside the car) [m]
text_y: 2.5          # [m]
text_z: 2.5          # [m]
publish_period: 0.1  # [s] of state time
