"""Scores against ground truth: floor masks (IoU, precision, recall), ranges and frontiers."""
