"""trailer_description's Python modules: `screenshot` (rviz on a virtual X server, and the
checks of its pictures, shared by the screenshot tests of this package and launch_configs)."""
