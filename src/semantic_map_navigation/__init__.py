"""ROS-free core of semantic_map_navigation: world model, simulation, and (later) dataset
generation, segmentation, localisation, semantic map and task execution."""
