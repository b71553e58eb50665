"""3-D object localisation: segmentation labels + organized cloud -> per-class points -> Euclidean
clusters -> gravity-aligned boxes -> object boxes completed from the classes' known sizes."""
