# What a run was started with, published latched so that a bag explains itself.
Header header
string scenario          # e.g. straight_perturbed, lane_change, vsc_understeer
string vehicle_file      # parameter file the plant loaded
string git_revision      # revision of the workspace (git describe), or "unknown"
string parameters_yaml   # every parameter of the run, as YAML
