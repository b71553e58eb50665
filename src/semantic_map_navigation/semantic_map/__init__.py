"""The transformable semantic map: objects and spots kept up to date from detections."""
