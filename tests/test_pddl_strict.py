"""ada.pddl.strict, and every PDDL file ada ships or writes, read by tarski and by unified-planning.

Shipped: every ``*.pddl`` in the package. Written: a learned library (``library.pddl`` of a small
simulated run), generated Mini Minecraft problems, the Fast Downward canonical text, the ALFRED
ground-truth domain and problems. The differences between ada's tolerant parser and the strict
readers are pinned in ``DIFFERENCES`` (the table of ``docs/pddl.md``).
"""

from __future__ import annotations

import logging
from functools import lru_cache
from pathlib import Path

import pytest

import ada
from ada.core.domain import Domain
from ada.errors import DataNotFound, ParseError, StrictPDDLError
from ada.pddl import parse_domain, parse_problem
from ada.pddl.strict import (
    ADA, READERS, TARSKI, UP, StrictIssue, StrictReport, check_all, check_strict, check_up, combine, read_strict,
    strict_check_files,
)

PACKAGE = Path(ada.__file__).parent
MINECRAFT = ("mining", "crafting", "compositional")

DOMAIN = """(define (domain d)
  (:requirements :strips :typing :negative-preconditions)
  (:types t)
  (:constants C - t)
  (:predicates (p ?x - t) (q))
  (:action a
    :parameters (?x - t)
    :precondition (and (p ?x) (not (q)))
    :effect (and (q) (not (p ?x))))
)
"""
PROBLEM = """(define (problem pr)
  (:domain d)
  (:objects o1 - t)
  (:init (p o1))
  (:goal (q))
)
"""


def _ok(report: StrictReport) -> None:
    assert report.ok, "\n".join(report.lines())


# --------------------------------------------------------------------------- the module


def test_standard_text_is_accepted_by_both_readers():
    report = check_all(DOMAIN, PROBLEM)
    _ok(report)
    assert report.readers == READERS and report.warnings == ()
    assert report.problem is not None and report.problem.name == "pr"
    assert report.message() == "strict PDDL: accepted by tarski, unified-planning"
    assert check_up(DOMAIN, PROBLEM).problem.name == "pr"
    assert read_strict(DOMAIN, PROBLEM).name == "pr"


def test_tarski_syntax_error_has_line_column_and_excerpt():
    text = DOMAIN.replace("(:constants C - t)", "(:constants C - t")
    report = check_strict(text, source="d.pddl")
    assert not report.ok and report.problem is None
    e = report.errors[0]
    assert (e.reader, e.source, e.line) == (TARSKI, "d.pddl", 5) and e.column > 0
    assert e.message.startswith("syntax error:") and e.text == "(:predicates (p ?x - t) (q))"
    assert str(e).startswith("d.pddl:5:")


def test_tarski_semantic_error_points_into_the_problem():
    report = check_strict(DOMAIN, PROBLEM.replace("(p o1)", "(p o2)"), problem_source="p.pddl")
    (e,) = report.errors
    assert (e.source, e.line) == ("p.pddl", 4) and "o2" in e.message and e.text == "(:init (p o2))"
    undefined = check_strict(DOMAIN.replace("(not (q))", "(not (r))")).errors[0]
    assert (undefined.source, undefined.line) == ("domain", 8) and "UndefinedPredicate" in undefined.message


def test_read_strict_raises_a_parse_error_subclass():
    with pytest.raises(StrictPDDLError) as info:
        read_strict(DOMAIN, PROBLEM.replace("(:goal (q))", "(:goal (q)"), problem_source="p.pddl")
    assert isinstance(info.value, ParseError)
    assert (info.value.source, info.value.line) == ("p.pddl", 7)  # the missing ')': at the end of the text


def test_unified_planning_errors_are_attributed_to_the_right_file():
    bad_problem = check_up(DOMAIN, PROBLEM.replace("(p o1)", "(p o2)"), problem_source="p.pddl")
    assert not bad_problem.ok and bad_problem.errors[0].source == "p.pddl"
    bad_domain = check_up(DOMAIN.replace("(:predicates", "(:predicates ("), PROBLEM, source="d.pddl")
    assert bad_domain.errors[0].source == "d.pddl" and bad_domain.errors[0].line == 5
    typed = check_up(DOMAIN.replace("(not (q))", "(not (r))"), PROBLEM, source="d.pddl")
    assert typed.errors[0].source == "d.pddl"  # a semantic error: found by reading the domain alone


def test_domain_name_mismatch_is_a_warning_and_logging_is_left_alone():
    root = logging.getLogger()
    handlers = list(root.handlers)
    report = check_strict(DOMAIN, PROBLEM.replace("(:domain d)", "(:domain other)"), problem_source="p.pddl")
    assert report.ok and root.handlers == handlers
    (w,) = report.warnings
    assert (w.reader, w.source) == (TARSKI, "p.pddl") and '"d" vs "other"' in w.message


def test_ada_warnings_undeclared_requirements_and_declared_object():
    text = DOMAIN.replace(":negative-preconditions", "").replace("(:types t)", "(:types t object)")
    report = check_strict(text)
    assert report.ok
    messages = [w.message for w in report.warnings if w.reader == ADA]
    assert messages[0] == "uses requirements it does not declare: :negative-preconditions"
    assert "'object'" in messages[1]
    assert check_strict("no pddl here").warnings == ()  # ada's parser cannot read it: no warnings


def test_case_insensitive_option():
    upper = DOMAIN.replace("(:types", "(:TYPES").replace(":action", ":ACTION")
    assert not check_strict(upper).ok
    _ok(check_strict(upper, case_insensitive=True))
    _ok(check_up(upper))  # unified-planning lower-cases everything


def test_report_lines_message_and_combine():
    e = StrictIssue(UP, "boom", "p.pddl", 3, 4, "(x)")
    w = StrictIssue(ADA, "hm", "d.pddl")
    r = combine(StrictReport((TARSKI,), (), (w,)), StrictReport((UP,), (e,)))
    assert not r.ok and r.readers == (TARSKI, UP)
    assert r.lines() == ("error: p.pddl:3:4: unified-planning: boom (near '(x)')", "warning: d.pddl: ada: hm")
    assert r.message() == "strict PDDL: 1 error (tarski, unified-planning): p.pddl:3:4: unified-planning: boom (near '(x)')"
    with pytest.raises(StrictPDDLError, match="boom"):
        r.raise_for_errors()
    assert StrictReport((TARSKI,), (), (w,)).message() == "strict PDDL: accepted by tarski (1 warning)"


def test_strict_check_files(tmp_path):
    (tmp_path / "d.pddl").write_text(DOMAIN)
    (tmp_path / "p.pddl").write_text(PROBLEM.replace("(:goal (q))", "(:goal (q)"))
    domain_only = strict_check_files(tmp_path / "d.pddl")
    _ok(domain_only)
    report = strict_check_files(tmp_path / "d.pddl", tmp_path / "p.pddl", readers=(TARSKI,))
    assert report.readers == (TARSKI,) and not report.ok
    assert report.errors[0].source == str(tmp_path / "p.pddl")
    with pytest.raises(DataNotFound):
        strict_check_files(tmp_path / "missing.pddl")
    with pytest.raises(ValueError, match="unknown strict reader"):
        strict_check_files(tmp_path / "d.pddl", readers=("val",))


# --------------------------------------------------------------------------- ours vs the strict readers

H = "(define (domain d) (:requirements :strips :typing)"
PD = "(:types t) (:predicates (p ?x - t) (q))"
ACT = "(:action a :parameters (?x - t) :precondition {pre} :effect {eff})"


def _dom(body: str) -> str:
    return f"{H} {body})"


# (name, domain, problem, ada's parser reads it, tarski reads it, unified-planning reads it);
# docs/pddl.md lists the same cases.
DIFFERENCES = [
    ("constants after predicates", _dom("(:types t) (:predicates (p ?x - t)) (:constants C - t)"), None, True, False, False),
    ("chatter and fences", f"Here it is:\n```pddl\n{_dom(PD)}\n```", None, True, False, False),
    ("upper-case keywords", _dom("(:TYPES t) (:PREDICATES (p ?x - t))"), None, True, False, True),
    ("free variable in an action", _dom(PD + " " + ACT.format(pre="(p ?y)", eff="(q)")), None, True, False, False),
    ("undeclared predicate", _dom(PD + " " + ACT.format(pre="(r ?x)", eff="(q)")), None, True, False, False),
    ("undeclared constant", _dom(PD + " " + ACT.format(pre="(p K)", eff="(q)")), None, True, False, False),
    ("empty effect ()", _dom(PD + " " + ACT.format(pre="(p ?x)", eff="()")), None, True, False, True),
    ("action without :parameters", _dom(PD + " (:action a :precondition (q) :effect (not (q)))"), None, True, False, False),
    ("or with one argument", _dom(PD + " " + ACT.format(pre="(or (p ?x))", eff="(q)")), None, True, False, True),
    ("exists without variables", _dom(PD + " " + ACT.format(pre="(exists () (q))", eff="(q)")), None, True, False, False),
    ("quantifier re-binds a parameter", _dom(PD + " " + ACT.format(pre="(exists (?x - t) (p ?x))", eff="(q)")), None, True, False, True),
    ("subtype before its parent", _dom("(:types a - b b - object) (:predicates (p ?x - a))"), None, True, False, True),
    ("undeclared parent type", _dom("(:types a - b) (:predicates (p ?x - a))"), None, True, False, True),
    ("type and predicate share a name", _dom("(:types p) (:predicates (p ?x - p))"), None, True, False, False),
    ("names differ only in case", _dom("(:types t) (:constants A a - t) (:predicates (p ?x - t))"), None, True, False, False),
    ("either type", _dom("(:types t u) (:predicates (p ?x - (either t u)))"), None, True, False, False),
    ("declared type object", _dom("(:types tile object) (:predicates (p ?x - object))"), None, True, True, True),
    ("undeclared requirements", "(define (domain d) (:requirements :strips) (:types t) (:predicates (p ?x - t)))",
     None, True, True, True),
    ("= over unrelated types", f"{H[:-1]} :equality) (:types t u) (:predicates (q)) "
     "(:action a :parameters (?x - t ?y - u) :precondition (not (= ?x ?y)) :effect (q)))", None, True, True, False),
    ("action named like a constant", _dom("(:types t) (:constants Furnace - t) (:predicates (q)) "
     "(:action furnace :parameters () :precondition (q) :effect (not (q)))"), None, True, True, False),
    ("object re-declares a constant", _dom("(:types t) (:constants C - t) (:predicates (p ?x - t))"),
     "(define (problem x) (:domain d) (:objects C - t) (:init) (:goal (p C)))", True, False, False),
    ("ill-typed initial fact", _dom("(:types t u) (:constants K - u) (:predicates (p ?x - t))"),
     "(define (problem x) (:domain d) (:objects o - u) (:init (p o)) (:goal (p o)))", True, False, False),
    ("object typed object, domain never says object", _dom(PD),
     "(define (problem x) (:domain d) (:objects o - object) (:init) (:goal (q)))", True, True, False),
    ("quantified variable of type object, domain never says object",
     _dom(PD + " " + ACT.format(pre="(exists (?z - object) (q))", eff="(q)")), None, True, True, False),
]


def _ours(domain: str, problem: str | None) -> bool:
    try:
        parse_domain(domain)
        if problem is not None:
            parse_problem(problem)
    except ParseError:
        return False
    return True


@pytest.mark.parametrize("name,domain,problem,ours,tarski,up", DIFFERENCES, ids=[d[0] for d in DIFFERENCES])
def test_documented_differences(name, domain, problem, ours, tarski, up):
    assert (_ours(domain, problem), check_strict(domain, problem).ok, check_up(domain, problem).ok) == (ours, tarski, up)


def test_differences_are_listed_in_the_docs():
    doc = (PACKAGE.parent / "docs" / "pddl.md").read_text()
    missing = [name for name, *_ in DIFFERENCES if name not in doc]
    assert not missing, missing


# --------------------------------------------------------------------------- shipped files

# Files the strict readers reject, with the reason (xfail(strict): remove the entry once fixed).
KNOWN_REJECTED = {
    "envs/pddl/domains/logistics.pddl": "tarski: a subtype is declared before its parent type "
                                        "(truck airplane - vehicle before vehicle - physobj); "
                                        "reorder the :types section",
}


def _shipped() -> list[Path]:
    return sorted(PACKAGE.rglob("*.pddl"))


def _pair(path: Path) -> tuple[str, str | None, Path | None]:
    """(domain text, problem text or None, domain path) for a shipped file: a problem's domain is
    the file of that name in its folder or the nearest folder above (``keys/problems/p00.pddl``)."""
    text = path.read_text()
    if "(problem" not in text.lower():
        return text, None, None
    name = parse_problem(text, str(path)).domain_name
    for folder in (path.parent, *path.parent.parents):
        for cand in sorted(folder.glob("*.pddl")):
            t = cand.read_text()
            if "(problem" not in t.lower() and parse_domain(t, str(cand)).name == name:
                return t, text, cand
        if folder == PACKAGE:
            break
    raise AssertionError(f"no domain {name!r} for {path}")


def _shipped_params():
    out = []
    for p in _shipped():
        rel = p.relative_to(PACKAGE).as_posix()
        marks = [pytest.mark.xfail(reason=KNOWN_REJECTED[rel], strict=True)] if rel in KNOWN_REJECTED else []
        out.append(pytest.param(p, id=rel, marks=marks))
    return out


def test_there_are_shipped_files():
    assert any(p.name == "domain.pddl" for p in _shipped()) and any(p.name == "problem.pddl" for p in _shipped())


@pytest.mark.parametrize("path", _shipped_params())
def test_shipped_file_is_read_by_tarski_and_unified_planning(path):
    domain, problem, _ = _pair(path)
    _ok(check_all(domain, problem, source=str(path)))


# --------------------------------------------------------------------------- files ada writes


@pytest.fixture(scope="module")
def learned_run(tmp_path_factory):
    from ada.runs.learning import learn_benchmark

    out = tmp_path_factory.mktemp("strict") / "run"
    learn_benchmark("mining", out, llm="simulated:0", source="generated", limit=4, iterations=1)
    return out


def test_learned_library_files_are_read_by_tarski_and_unified_planning(learned_run):
    files = sorted(learned_run.rglob("*.pddl"))
    assert {f.name for f in files} == {"library.pddl"} and len(files) == 2
    for f in files:
        report = strict_check_files(f)
        _ok(report)
        assert len(parse_domain(f.read_text()).library) > 0


@lru_cache(maxsize=None)
def _minecraft(benchmark: str, every: bool = False):
    """(ground-truth domain, generated tasks): the first task (the generator's, seed 0, as
    ``load_tasks(benchmark, source="generated")`` starts) or, ``every``, all of ``load_tasks``."""
    from ada.envs.registry import load_tasks
    from ada.envs import minecraft
    from ada.envs.minecraft.generator import generate_benchmark

    domain = Domain(minecraft.vocabulary(), minecraft.ground_truth_library())
    if every:
        return domain, load_tasks(benchmark, source="generated")
    return domain, generate_benchmark(benchmark, 0, n_train=1, n_valid=0)


@pytest.mark.parametrize("benchmark", MINECRAFT)
def test_generated_minecraft_problem_is_read_by_tarski(benchmark):
    domain, tasks = _minecraft(benchmark)
    report = check_strict(domain.to_pddl(), tasks[0].problem.to_pddl())
    _ok(report)
    # what tarski accepts but is not standard: inherited from the reference vocabulary
    assert {w.message.split(":")[0] for w in report.warnings} == {
        "Domain names as declared in domain and instance files do not coincide",
        "uses requirements it does not declare",
        "declares the type 'object'",
    }


@pytest.mark.slow  # fast: the FD text and the learned library cover this vocabulary with UP
def test_generated_minecraft_problem_is_read_by_unified_planning():
    domain, tasks = _minecraft("mining")
    _ok(check_up(domain.to_pddl(), tasks[0].problem.to_pddl()))


@pytest.mark.parametrize("benchmark", MINECRAFT)
def test_fast_downward_canonical_text_is_read_by_tarski(benchmark):
    from ada.planning.fd_pddl import fd_domain_and_problem

    domain, tasks = _minecraft(benchmark)
    report = check_strict(*fd_domain_and_problem(domain, tasks[0].problem))
    _ok(report)
    assert report.warnings == ()  # FD's text renames 'object' and declares every requirement


def test_fast_downward_canonical_text_is_read_by_unified_planning():
    from ada.planning.fd_pddl import fd_domain_and_problem

    domain, tasks = _minecraft("mining")
    _ok(check_up(*fd_domain_and_problem(domain, tasks[0].problem)))


def test_alfred_domain_and_toy_problem_are_read_by_tarski_and_unified_planning():
    from ada.core.formula import Atom
    from ada.envs.alfred import alfred_vocabulary, ground_truth_library
    from ada.envs.alfred.problem import scene_problem
    from ada.envs.alfred.simulator import AlfredSimulator
    from ada.envs.alfred.toy import APPLE, toy_scene

    domain = Domain(alfred_vocabulary(), ground_truth_library())
    problem = scene_problem(AlfredSimulator(toy_scene()), Atom("isHot", (APPLE,)), "toy")
    _ok(check_all(domain.to_pddl(), problem.to_pddl()))


def _alfred_domain() -> Domain:
    from ada.envs.alfred import alfred_vocabulary, ground_truth_library

    return Domain(alfred_vocabulary(), ground_truth_library())


def _has_toaster_receptacle(task) -> bool:
    return any(a.predicate == "receptacleType" and a.args[1] == "ToasterType" for a in task.problem.init)


TOASTER = ("ALFRED scenes with a toaster receptacle state (receptacleType <toaster> ToasterType), but the "
           "vocabulary declares ToasterType an otype constant: both readers reject the ill-typed fact "
           "(ada.envs.alfred, 158 of the 223 tasks)")


def _first_alfred_task(shared_data):
    from ada.envs.alfred.learning import ALFRED_TASK_SETS
    from ada.envs.alfred.tasks import load_benchmark

    (task,) = load_benchmark(ALFRED_TASK_SETS["alfred"], shared_data, limit=1).tasks
    assert not _has_toaster_receptacle(task)
    return task


def test_alfred_problem_is_read_by_tarski(shared_data):
    _ok(check_strict(_alfred_domain().to_pddl(), _first_alfred_task(shared_data).problem.to_pddl()))


@pytest.mark.slow
def test_alfred_problem_is_read_by_unified_planning(shared_data):  # the toy problem is checked fast
    _ok(check_up(_alfred_domain().to_pddl(), _first_alfred_task(shared_data).problem.to_pddl()))


@pytest.mark.xfail(reason=TOASTER, strict=True)
def test_alfred_problem_with_a_toaster_receptacle(shared_data):
    from ada.envs.alfred.tasks import load_records, parse_benchmark_name, task_for_record

    which, _ = parse_benchmark_name("alfred-223")
    rec = next(r for r in load_records(which, str(shared_data))
               if r.file_name.endswith("Tomato-None-Microwave-8/trial_T20190907_205050_993517"))
    task = task_for_record(rec, rec.file_name, "alfred-223", str(shared_data))
    assert _has_toaster_receptacle(task)
    _ok(check_strict(_alfred_domain().to_pddl(), task.problem.to_pddl()))


# --------------------------------------------------------------------------- slow sweeps


@pytest.mark.slow
@pytest.mark.parametrize("benchmark", MINECRAFT)
def test_every_generated_minecraft_problem_and_fd_text_is_read_by_tarski(benchmark):
    from ada.planning.fd_pddl import fd_domain_and_problem

    domain, tasks = _minecraft(benchmark, every=True)
    assert tasks[0].problem == _minecraft(benchmark)[1][0].problem
    text = domain.to_pddl()
    for t in tasks:
        _ok(check_strict(text, t.problem.to_pddl(), problem_source=t.id))
        _ok(check_strict(*fd_domain_and_problem(domain, t.problem), problem_source=t.id))
    for t in tasks[:5]:
        _ok(check_up(text, t.problem.to_pddl(), problem_source=t.id))


@pytest.mark.slow
def test_every_alfred_problem_is_read_by_tarski_except_the_toaster_scenes(shared_data):
    from ada.envs.registry import load_tasks

    text = _alfred_domain().to_pddl()
    rejected, expected = set(), set()
    for t in load_tasks("alfred", data_root=shared_data):
        report = check_strict(text, t.problem.to_pddl(), problem_source=t.id)
        if not report.ok:
            rejected.add(t.id)
            assert "SortMismatch" in report.errors[0].message and "toastertype" in report.errors[0].message
        if _has_toaster_receptacle(t):
            expected.add(t.id)
    assert rejected == expected  # TOASTER


@pytest.mark.slow
def test_larger_learned_library_is_read_by_tarski_and_unified_planning(tmp_path):
    from ada.runs.learning import learn_benchmark

    learn_benchmark("mining", tmp_path / "run", llm="simulated:0", source="generated", limit=20, iterations=2)
    for f in sorted((tmp_path / "run").rglob("library.pddl")):
        _ok(strict_check_files(f))
