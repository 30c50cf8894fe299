"""Benchmarks behind ``soccer-marl bench``: each writes its figures to a JSON file."""
