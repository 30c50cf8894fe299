"""League self-play: ratings, matchmaking, the registry and trainer, the tournament runner.

Filled in by the league issues; the package exists so that the distribution installs its layout.
"""
