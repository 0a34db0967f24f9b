"""The simulated model — a deterministic, seeded TEST DOUBLE (never an LLM).

Answers goal / decompose / operator requests from a :class:`GroundTruthOracle`, corrupted with
configurable :class:`ErrorRates`, in the text formats of the published GPT-3.5 completions; can be
served over a local OpenAI-compatible endpoint (:class:`SimulatedServer`) so cassettes are recorded
through the real HTTP path.
"""

from ada.llm.simulated.behaviour import ServerBehaviour, request_id
from ada.llm.simulated.model import SimAnswer, SimulatedBackend, stable_rng
from ada.llm.simulated.oracle import DictOracle, GroundTruthOracle, siblings
from ada.llm.simulated.rates import APPLIES, MODES, ErrorRates
from ada.llm.simulated.server import SimulatedServer

__all__ = [
    "APPLIES",
    "MODES",
    "DictOracle",
    "ErrorRates",
    "GroundTruthOracle",
    "ServerBehaviour",
    "SimAnswer",
    "SimulatedBackend",
    "SimulatedServer",
    "request_id",
    "siblings",
    "stable_rng",
]
