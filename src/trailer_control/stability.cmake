# Stability engine (rank-one delayed roots, car-trailer stability analysis) and the
# trailer_stability command-line tool. Included from CMakeLists.txt.
