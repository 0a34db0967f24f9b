"""The receipt journal and the cache's staged answers."""

from __future__ import annotations

from ada.llm import ChatRequest, RequestTag, SimulatedBackend, SqliteCache
from ada.llm.journal import ReceiptJournal
from ada.llm.simulated.toy import toy_oracle


def test_append_get_discard_and_the_file_goes_when_empty(tmp_path):
    j = ReceiptJournal(tmp_path / "j.jsonl")
    assert not j.path.exists() and len(j) == 0
    j.append("a", [1, "x"])
    j.append("b", [2, "y"])
    j.append("a", [9, "ignored"])  # first row wins
    assert j.get("a") == [1, "x"] and "b" in j and j.path.exists()
    again = ReceiptJournal(j.path)  # another process finds them
    assert again.get("b") == [2, "y"] and len(again) == 2
    j.discard(["a"])
    assert ReceiptJournal(j.path).get("a") is None and ReceiptJournal(j.path).get("b") == [2, "y"]
    j.discard(["b", "never-there"])
    assert not j.path.exists()


def test_a_truncated_last_line_is_ignored(tmp_path):
    path = tmp_path / "j.jsonl"
    j = ReceiptJournal(path)
    j.append("a", [1])
    with path.open("a") as f:
        f.write('{"key": "b", "row": [2')  # the process was killed mid-write
    assert ReceiptJournal(path).get("a") == [1] and ReceiptJournal(path).get("b") is None


def test_staged_answers_are_hits_until_committed(tmp_path):
    req = ChatRequest.from_prompt("m", "p", tag=RequestTag("goal", "t-stick", 0))
    reply = SimulatedBackend(toy_oracle(), seed=1).sample(req, 0)
    cache = SqliteCache(tmp_path / "c.sqlite")
    cache.stage("k", req, reply)
    assert cache.lookup("k") == (reply, True) and cache.get("k") == reply and len(cache) == 0
    cache.close()
    reopened = SqliteCache(tmp_path / "c.sqlite")  # e.g. after a crash
    assert reopened.lookup("k") == (reply, True)
    reopened.commit_staged("k")
    reopened.discard_staged(["k"])
    assert reopened.lookup("k") == (reply, False) and len(reopened) == 1
    assert not (tmp_path / "c.sqlite.pending.jsonl").exists()


def test_entries_already_committed_are_dropped_when_the_cache_opens(tmp_path):
    req = ChatRequest.from_prompt("m", "p", tag=RequestTag("goal", "t-stick", 0))
    reply = SimulatedBackend(toy_oracle(), seed=1).sample(req, 0)
    cache = SqliteCache(tmp_path / "c.sqlite")
    cache.stage("k", req, reply)
    cache.put("k", req, reply)  # committed, then the process died before the journal was cleaned
    cache.close()
    SqliteCache(tmp_path / "c.sqlite").close()
    assert not (tmp_path / "c.sqlite.pending.jsonl").exists()
