"""The audit of the authors' published GPT-3.5 definitions (needs ../shared/data)."""

from __future__ import annotations

import pytest

from ada.audit.published import audit_published
from ada.llm.published import PublishedRun


@pytest.fixture(scope="module", params=["mining", "crafting", "alfred-dev"])
def published(request, shared_data):
    return request.param, audit_published(request.param)


def test_every_completion_is_audited_or_listed(published):
    run, audit = published
    r = PublishedRun(run)
    n = sum(len(r.outputs("operator", it, k)) for it in r.iterations() for k in r.keys("operator", it))
    assert len(audit.candidates) + len(audit.unaudited) >= n  # a completion may hold several definitions
    assert {a.name.split(".")[0] for a in audit.candidates} | {u[0] for u in audit.unaudited} == {
        f"{k}@{it}#{j}" for it in r.iterations() for k in r.keys("operator", it)
        for j in range(len(r.outputs("operator", it, k)))}
    assert all(a.status == "definition" and a.source for a in audit.candidates)


def test_consistent_with_the_type_signature_check(shared_data):
    """``ada.runs.replay.audit_published_operators`` says which rules no definition names exactly the
    right types for; an exact definition has the right types, so none of those rules has one."""
    from ada.runs.replay import audit_published_operators

    for run in ("mining", "crafting"):
        audit = audit_published(run)
        exact = {a.truth for a in audit.candidates if a.exact}
        for rule, right, _ in audit_published_operators(run):
            if not right:
                assert rule not in exact, (run, rule)
        assert exact  # and GPT-3.5 did get some right


def test_what_gpt35_got_wrong_in_mining(shared_data):
    audit = audit_published("mining")
    potato = [a for a in audit.candidates if a.base == "mine-potato"]
    assert potato and all(a.truth == "mine-potato" for a in potato)
    assert all("extra-argument" in a.kinds() for a in potato)  # it asks for a tool
    assert all("invented-constant" in a.kinds(repaired=True) for a in potato)  # a Shovel, which repair drops
