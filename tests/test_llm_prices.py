"""Per-model price tables from JSON / TOML files, merged over the default 2023 prices."""

from __future__ import annotations

import pytest

from ada.errors import ConfigError, DataNotFound
from ada.llm import DEFAULT_PRICES, ChatRequest, Price, RequestTag, Usage, load_prices, make_llm, price_table
from ada.llm.simulated.toy import toy_oracle


def test_json_and_toml_per_1k_and_per_1m(tmp_path):
    j = tmp_path / "p.json"
    j.write_text('{"llama3": {"input_per_1m": 0.2, "output_per_1m": 0.4}, "*": {"input_per_1k": 0.001, "output_per_1k": 0}}')
    t = tmp_path / "p.toml"
    t.write_text('[prices."qwen2.5"]\ninput_per_1k = 0.5\noutput_per_1k = 1.5\n')
    assert load_prices(j) == {"llama3": Price(0.0002, 0.0004), "*": Price(0.001, 0.0)}
    assert load_prices(t) == {"qwen2.5": Price(0.5, 1.5)}
    merged = price_table(t)
    assert merged["qwen2.5"] == Price(0.5, 1.5) and merged["gpt-3.5-turbo-16k"] == DEFAULT_PRICES["gpt-3.5-turbo-16k"]
    assert price_table(None) == dict(DEFAULT_PRICES)
    assert price_table({"x": Price(1, 1)}) == {"x": Price(1, 1)}  # a mapping replaces the defaults, as before


def test_bad_tables(tmp_path):
    with pytest.raises(DataNotFound):
        load_prices(tmp_path / "none.toml")
    bad = tmp_path / "bad.json"
    for text, match in [('{"m": {"input": 1}}', "needs input_per_1k"), ('{"m": {"input_per_1k": "a lot"}}', "numbers"),
                        ("[1, 2]", "must map"), ("{not json", "not valid JSON")]:
        bad.write_text(text)
        with pytest.raises(ConfigError, match=match):
            load_prices(bad)


def test_make_llm_prices_file_and_spec_option(tmp_path):
    p = tmp_path / "prices.toml"
    p.write_text('["my-local-model"]\ninput_per_1k = 1.0\noutput_per_1k = 2.0\n')
    req = ChatRequest.from_prompt("my-local-model", "x" * 400, tag=RequestTag("goal", "t-stick", 0))
    for llm in (make_llm("simulated:1", oracle=toy_oracle(), prices=p), make_llm(f"simulated:1?prices={p}", oracle=toy_oracle())):
        r = llm.sample_reply(req, 0)
        assert llm.usage().dollars == pytest.approx(r.usage.prompt_tokens / 1000 + r.usage.completion_tokens / 1000 * 2)
        assert llm.usage().unpriced_models == ()
        assert llm.accountant.cost("gpt-4", Usage(1000, 0)) == pytest.approx(0.03)  # defaults kept
