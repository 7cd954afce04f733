"""launch_configs: run-info publisher, bag analysis (bag_report), batch view and gain sweeps.

Modules:
- analysis: pure numpy response analysis (decay-rate fit, settling time, verdict, jackknife).
- bag_io:   reading and validating bags of a run (rosbag), RunInfo parsing.
- theory:   the run's parameters -> trailer_stability roots/chart (subprocess, no ROS master).
- report:   Markdown + PNG report of one run.
- batch:    the paper 000 Fig. 5 view over a folder of bags.
- sweep:    grid of gain points run headless in lockstep, summarised and drawn.
"""
