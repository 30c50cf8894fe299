"""The environment's agent errors. Actions themselves, their spaces, units and clipping, are
the skill's (:mod:`soccer_marl.skills.walk`)."""

from __future__ import annotations


class UnknownAgentError(ValueError, KeyError):
    """An agent name that the environment does not have."""

    def __str__(self) -> str:  # KeyError would print the message quoted
        return str(self.args[0]) if self.args else ""
