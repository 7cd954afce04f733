# Paper 003, understeer vehicle (vsc_delay/config/vsc_understeer.yaml), PAC2002 tyres (section 5),
# the perturbation scenario of section 5.3 from vsc_delay/launch/vsc_closed_loop.launch
# (scenario:=us): steady cornering, an impact-like yaw-rate perturbation at t = 1 s,
# gains of the decay-rate optimum for tau = 0.2 s. Top-level keys are node names; the
# vehicle, speed, steering and gains come from vsc_closed_loop.launch and vsc.launch arguments.
vsc_plant:
  tyre_model: pac2002
vsc_controller:
  tyre_model: pac2002
