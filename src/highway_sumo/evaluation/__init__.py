"""Evaluation: policies on held-out seeds, episodes, and the statistics of their results."""
