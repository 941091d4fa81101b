"""Loads, supports, sections, analysis driving and member design on a model."""
