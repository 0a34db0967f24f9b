from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ada.baselines.code_api import MinecraftWorld
from ada.baselines.code_check import check_program

API = MinecraftWorld.api_names()


def kinds(src: str) -> set[str]:
    return {v.kind for v in check_program(src, API)}


def test_plain_skill_program_passes():
    src = (
        "import math\nfrom itertools import chain\n\n"
        "def go(o):\n    \"\"\"doc\"\"\"\n    t = location_of(o)\n    if t is not None:\n        move_to(t)\n"
        "    return [x for x in chain([1], [2])]\n\n"
        "go('o1')\nprint(math.sqrt(4), inventory()['i1'])\n"
    )
    assert check_program(src, API) == ()


@pytest.mark.parametrize("src", ["import os", "import subprocess", "import socket", "import sys", "import time",
                                 "from os import path", "from . import x", "import os.path", "from math import *",
                                 "import importlib", "import ctypes", "from shutil import rmtree", "import signal",
                                 "from signal import SIGKILL", "import posix", "import resource",
                                 "import collections.abc", "from functools import wraps",
                                 "from functools import update_wrapper as u", "from collections import UserString"])
def test_forbidden_imports(src):
    assert "forbidden-import" in kinds(src)


@pytest.mark.parametrize("src", ["open('/etc/passwd')", "eval('1')", "exec('x=1')", "compile('1','','eval')",
                                 "__import__('os')", "getattr(move_to, 'x')", "globals()", "vars()", "type(1)",
                                 "breakpoint()", "input()"])
def test_forbidden_calls(src):
    got = kinds(src)
    assert got & {"forbidden-call", "forbidden-name"}, got


@pytest.mark.parametrize("src", ["x = ().__class__", "move_to.__self__", "g = (i for i in []); g.gi_frame",
                                 "f.f_globals", "e.__traceback__", "inventory._x", "a.__dict__"])
def test_forbidden_attributes(src):
    assert "forbidden-attribute" in kinds(src)


@pytest.mark.parametrize("src,kind", [
    ("class A:\n    pass", "forbidden-construct"),
    ("async def f():\n    pass", "forbidden-construct"),
    ("def move_to(t):\n    pass", "shadows-api"),
    ("mine = 3", "shadows-api"),
    ("def f(craft):\n    return craft", "shadows-api"),
    ("x = __builtins__", "forbidden-name"),
    ("def f(\n", "syntax-error"),
])
def test_other_violations(src, kind):
    assert kind in kinds(src)


@pytest.mark.parametrize("src", [
    # the example: module globals and the real builtins through a format field
    "print('{0.__func__.__globals__}'.format(move_to))",
    "'{0.__class__.__mro__}'.format(1)",
    "'{0.__class__.__base__.__subclasses__}'.format(())",
    "'{x.__self__.__class__}'.format_map({'x': move_to})",
    "import collections\n'{a.__class__}'.format_map(collections.defaultdict(str))",
    "'{0[__builtins__]}'.format(d)",
    "'{0[0].__globals__}'.format([move_to])",
    "'{0:{1.__class__}}'.format(1, 2)",          # a field inside a format spec
    "'{0:{1:{2.__globals__}}}'.format(1, 2, 3)",
    "f = '{0.__globals__}'.format\nf(move_to)",  # the bound method, called later
    "'{0.real}'.format(1)",                        # any attribute, even a harmless one
    "'{' '0.__globals__}'.format(move_to)",        # implicit concatenation is one literal
])
def test_format_fields_that_traverse_are_rejected(src):
    assert "forbidden-attribute" in kinds(src), check_program(src, API)


@pytest.mark.parametrize("src", [
    "fmt = '{0.__globals__}'\nfmt.format(move_to)",           # not a literal: unknown fields
    "('{0.' + '__globals__}').format(move_to)",
    "name = '__globals__'\nf'{{0.{name}}}'.format(move_to)",
    "str.format('{0.__globals__}', move_to)",                 # the unbound method
    "str.format_map('{x.__globals__}', {'x': move_to})",
    "g = str.format",
    "m = {'f': '{0.__globals__}'}\nm['f'].format(move_to)",
    "import collections\ncollections.UserString('{0.x}').format(1)",
])
def test_format_on_anything_but_a_literal_is_rejected(src):
    assert kinds(src) & {"forbidden-call", "forbidden-attribute"}, check_program(src, API)


@pytest.mark.parametrize("src", [
    "vars(move_to)", "getattr(move_to, '__self__')", "'{}'.format(vars())", "type(move_to).__mro__",
    "f'{move_to.__self__}'", "f'{1:{move_to.__self__}}'", "f'{move_to!r:>{move_to.__self__}}'",
])
def test_other_traversals_next_to_format_are_rejected(src):
    assert kinds(src) & {"forbidden-call", "forbidden-name", "forbidden-attribute"}, check_program(src, API)


@pytest.mark.parametrize("src", [
    "print('{} and {}'.format(1, 2))", "'{0!r:>10}'.format('x')", "'{name}: {n:03d}'.format(name='a', n=3)",
    "'{x}'.format_map({'x': 1})", "'{0:{1}}'.format(3.14159, '.2f')", "'{{0.x}}'.format()",
    "format(3.5, '.2f')", "'%s and %(k)s' % {'k': 1}", "print(f'{agent_location()}: {len(tiles()):>4}')",
])
def test_plain_formatting_passes(src):
    assert check_program(src, API) == ()


@pytest.mark.parametrize("src,ok", [
    ("import functools\nfunctools.reduce(max, [1, 2])", True),
    ("import functools\nfunctools.lru_cache(maxsize=None)", True),
    ("from collections import deque, Counter, defaultdict, namedtuple", True),
    ("import heapq, itertools, math\nheapq.heappush([], 1)\nitertools.chain([1])\nmath.sqrt(2)", True),
    ("import functools\nfunctools.update_wrapper", False),
    ("import functools\nfunctools.singledispatch", False),
    ("import functools as ft\nft.wraps", False),
    ("def f():\n    return ft.WRAPPER_UPDATES\nimport functools as ft", False),  # import after the use
    ("import collections\ncollections.abc", False),
])
def test_module_names_outside_the_allow_list_are_rejected(src, ok):
    got = kinds(src)
    assert (got == set()) if ok else ("forbidden-attribute" in got), check_program(src, API)


def test_violations_carry_lines():
    vs = check_program("x = 1\nimport os\n", API)
    assert vs[0].line == 2 and "os" in vs[0].detail


@settings(max_examples=150, deadline=None)
@given(st.text(max_size=200))
def test_check_never_raises(text):
    out = check_program(text, API)
    assert isinstance(out, tuple)


# ----------------------------------------------------------------------------- issue #32, item 5

ESCAPES = [
    # the two found: a class pattern's keyword attributes read the subject's attributes
    ("match 'x':\n    case str(format=fm):\n        fm", "forbidden-call"),
    ("match move_to:\n    case object(__globals__=g):\n        g", "forbidden-attribute"),
    # ten more
    ("match e:\n    case BaseException(__traceback__=tb):\n        tb", "forbidden-attribute"),
    ("match g:\n    case object(gi_frame=f):\n        f", "forbidden-attribute"),
    ("match int:\n    case object(mro=m):\n        m()", "forbidden-attribute"),
    ("match 'x':\n    case str(format_map=fm):\n        fm", "forbidden-call"),
    ("with open('/etc/passwd') as f:\n    pass", "forbidden-construct"),
    ("x = f'{move_to.__globals__}'", "forbidden-attribute"),
    ("x = list.__class_getitem__(int)", "forbidden-attribute"),
    ("def g():\n    yield 1\nh = g()\nx = h.gi_frame.f_globals", "forbidden-attribute"),
    ("try:\n    1 / 0\nexcept Exception as e:\n    x = e.__traceback__.tb_frame", "forbidden-attribute"),
    ("match {}:\n    case {**move_to}:\n        pass", "shadows-api"),
    ("match []:\n    case [*move_to]:\n        pass", "shadows-api"),
    ("match 1:\n    case move_to:\n        pass", "shadows-api"),
    ("class C:\n    pass", "forbidden-construct"),
    ("async def f():\n    pass", "forbidden-construct"),
]


@pytest.mark.parametrize("src, kind", ESCAPES)
def test_escapes_are_blocked_by_the_static_check(src, kind):
    found = check_program(src, api_names=("move_to",))
    assert kind in {v.kind for v in found}, found


def test_the_check_is_an_allow_list_of_constructs():
    import ast

    from ada.baselines.code_check import ALLOWED_NODES

    # a construct the check has no rule for is refused by default
    assert ast.With not in ALLOWED_NODES and ast.ClassDef not in ALLOWED_NODES
    found = check_program("with x:\n    pass")
    assert [v.kind for v in found] == ["forbidden-construct"] and "with" in found[0].detail
    # plain match statements over values and sequences stay usable
    ok = "match agent_location():\n    case (0, 0):\n        x = 1\n    case [a, *rest] if a:\n        x = a\n    case _:\n        x = 2"
    assert check_program(ok) == ()


def test_the_sandboxed_child_gets_an_environment_built_from_nothing(monkeypatch):
    from ada.baselines.sandbox import child_environment

    monkeypatch.setenv("MY_SECRET_TOKEN", "hunter2-hunter2")
    monkeypatch.setenv("OPENAI_API_KEY", "sk-test-not-a-real-key")
    env = child_environment()
    assert "MY_SECRET_TOKEN" not in env and "OPENAI_API_KEY" not in env and "HOME" not in env
    assert "hunter2" not in repr(env)
    assert set(env) == {"PYTHONPATH", "PYTHONHASHSEED", "PYTHONDONTWRITEBYTECODE", "PYTHONNOUSERSITE", "LC_ALL", "PATH"}
