"""2-D segmentation learnt from the self-labelled dataset: FCN models, training, inference."""
