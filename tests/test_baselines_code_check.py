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
                                 "import importlib", "import ctypes", "from shutil import rmtree"])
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


def test_violations_carry_lines():
    vs = check_program("x = 1\nimport os\n", API)
    assert vs[0].line == 2 and "os" in vs[0].detail


@settings(max_examples=150, deadline=None)
@given(st.text(max_size=200))
def test_check_never_raises(text):
    out = check_program(text, API)
    assert isinstance(out, tuple)
