"""Cassettes: recorded LLM answers that replay a run strictly, offline (``--llm cassette:PATH``).

A cassette is one concept in two file formats, told apart by the file itself:

=====================  =====================================================================
:mod:`.format`         ada's own format (``ada-cassette/1``): answers recorded at the LLM seam, by request key
:mod:`.record`         recording an ada cassette around any backend (``make_llm(spec, record=PATH)``)
:mod:`.replay`         strict, offline replay of an ada cassette (:class:`~.replay.CassetteBackend`)
:mod:`.vcr`            HTTP-level recordings made with vcrpy (:class:`~.vcr.VcrBackend`), record or replay
=====================  =====================================================================

The project's shipped cassettes (the default runs of ``ada learn BENCHMARK``) are
:mod:`ada.runs.cassettes`.
"""
