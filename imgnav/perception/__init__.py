"""Perception: floor segmentation, horizons (the polar range plot) and frontiers, [S08] Sect. II-A/B.

Pure stages: images, calibrations and params in; masks, polar plots and frontiers out.
"""
