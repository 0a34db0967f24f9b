"""ada's adapters to the machine, one each: files (:mod:`.files`: decode, parse, validate, atomic
writes), where the third-party data lives (:mod:`.paths`), the digest of the package's sources that
code versions are made of (:mod:`.sources`), and worker processes of ada's own (:mod:`.workers`).
The LLM's adapter is :mod:`ada.llm`; the planner processes' are in :mod:`ada.planning`.
"""
