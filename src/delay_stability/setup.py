# The Python package delay_stability (catkin_python_setup); its compiled part,
# delay_stability._delay_stability, is built by CMakeLists.txt (pybind11).
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["delay_stability"], package_dir={"": "python"}))
