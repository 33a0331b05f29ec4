"""Analyses on linear models and records (margins, step metrics, linear simulation)."""
