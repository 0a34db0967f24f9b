"""The learner: Algorithm 1 and what it keeps.

=====================  =====================================================================
:mod:`.loop`           ``run_iteration`` (the six steps of :mod:`ada.steps` in the paper's order) and ``learn``
:mod:`.state`          the frozen values an iteration maps to the next, and what it records
:mod:`.config`         the learner's configuration tree (pydantic, frozen; each default on its field)
:mod:`.repair`         syntax correction of LLM-proposed operators and goals, every change recorded
:mod:`.acceptance`     the paper's rule that keeps a candidate operator (b > tau_b and s/b > tau_r)
=====================  =====================================================================

Nothing here performs I/O: the LLM is reached through the seam (``ada.llm.LLM.answer_all``) and
runs and their files live in :mod:`ada.runs`.
"""
