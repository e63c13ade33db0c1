"""Fixtures of the generative tests."""
