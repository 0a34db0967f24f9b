"""Secret scrubbing shared by cassettes and error messages."""

from __future__ import annotations

from ada.llm.secrets import REDACTED, known_secrets, scrub


def test_scrub_known_values_key_shapes_and_bearer_tokens(monkeypatch):
    monkeypatch.setenv("OPENAI_API_KEY", "plain-env-secret-value")
    secrets = known_secrets("my-configured-key-123", None, "short")
    assert "short" not in secrets and secrets[0] == "plain-env-secret-value"
    text = ("key my-configured-key-123 env plain-env-secret-value sk-proj-AbC_def-1234567 "
            "Authorization: Bearer eyJhbGciOi.JIUzI1 and a desk-lamp, sk-short")
    out = scrub(text, secrets)
    for leaked in ("my-configured-key-123", "plain-env-secret-value", "AbC_def-1234567", "eyJhbGciOi"):
        assert leaked not in out
    assert out.count(REDACTED) == 4 and "desk-lamp" in out and "sk-short" in out and "Bearer <REDACTED>" in out
