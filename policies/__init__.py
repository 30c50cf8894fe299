"""Policies that command a Nao's walking engine: the interface, built-in and learned policies.

Filled in by the policies issue; the package exists so that the distribution installs its layout.
"""
