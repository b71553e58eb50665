from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(
    packages=["semantic_map_navigation", "semantic_map_navigation.sim", "semantic_map_navigation.ros",
              "semantic_map_navigation.dataset", "semantic_map_navigation.localisation",
              "semantic_map_navigation.segmentation", "semantic_map_navigation.segmentation.models",
              "semantic_map_navigation.euslisp_compat", "semantic_map_navigation.semantic_map",
              "semantic_map_navigation.tasks"],
    package_dir={"": "src"},
))
