"""discrete-actions: learning a robot's discrete actions from its continuous experience.

A teaching package for King & Oates, "The Importance of Being Discrete: Learning Classes of
Actions and Outcomes through Interaction" (Canadian AI 2001). See README.md.
"""

__version__ = "0.1.0"
