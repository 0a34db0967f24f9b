from ada.learner.acceptance import OperatorCounts, ScoringConfig, count_uses, verdict


def test_unused_is_rejected_with_reason():
    v = verdict(OperatorCounts("op", 0, 0))
    assert not v.accepted and v.reason.startswith("unused")


def test_failing_and_accepted():
    assert not verdict(OperatorCounts("op", 4, 2)).accepted  # ratio 0.5 is not > 0.5
    assert verdict(OperatorCounts("op", 4, 3)).accepted
    assert verdict(OperatorCounts("op", 4, 2), ScoringConfig(tau_r=0.4)).accepted
    assert not verdict(OperatorCounts("op", 2, 2), ScoringConfig(tau_b=2)).accepted


def test_count_uses_only_counts_named_operators():
    c = count_uses([("a", True), ("a", False), ("b", True), ("x", True)], ["a", "b"])
    assert (c["a"].b, c["a"].s, c["b"].b, c["b"].s) == (2, 1, 1, 1)
    assert "x" not in c
