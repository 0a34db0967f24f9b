"""Runs and their files: what ``ada learn`` / ``ada evaluate`` do with a run directory.

=====================  =====================================================================
:mod:`.learning`       the Python API behind ``ada learn`` and ``ada evaluate`` (start, resume, evaluate)
:mod:`.directory`      run directories: what a learning run writes, and how a stopped run resumes
:mod:`.schema`         the run files' schemas (pydantic): a corrupt file is one ``FileFormatError``
:mod:`.replay`         replaying the authors' published GPT-3.5 runs through ada's own loop
:mod:`.cassettes`      the project's shipped cassettes: the default runs' recorded answers
=====================  =====================================================================
"""
