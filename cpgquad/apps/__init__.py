"""Thin Hydra entry points, one per console script."""
