"""trailer_dynamics (Python): the car-trailer geometry the analysis and the visualisation share."""
