"""Self-labelled segmentation datasets: label frames from an annotated world, keep still and novel
frames, write them atomically, export to PASCAL VOC, and grade labels against ground truth."""
