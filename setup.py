from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(
    packages=["semantic_map_navigation", "semantic_map_navigation.sim", "semantic_map_navigation.ros"],
    package_dir={"": "src"},
))
