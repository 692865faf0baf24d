"""Morphology and gait searchers."""
