"""Adapters that hand the environments to learning libraries."""
