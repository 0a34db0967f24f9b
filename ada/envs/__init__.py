"""Environments: one package per environment (``ada.envs.minecraft``, ``ada.envs.alfred``).

Each package offers a low-level simulator implementing ``ada.core.env.Simulator``, the domain
vocabulary the learner writes operators over, benchmark loaders returning ``ada.core.env.Task``
values, and a ground-truth operator library for evaluation. Subpackages are imported on demand.
"""
