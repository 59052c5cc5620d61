"""paintlabel: painted-cloth RGB-D recordings to cloth-region datasets, models and grasps."""

__version__ = "0.1.0"
