"""Static check of generated code before it runs (first of the sandbox's three layers).

``check_program(source, api_names)`` walks the AST and reports every :class:`Violation`:

=======================  ======================================================================
kind                     what
=======================  ======================================================================
``forbidden-import``     ``import X`` / ``from X import ...`` for X not in :data:`ALLOWED_MODULES`
                         (``os``, ``signal``, ``subprocess``, ``socket``, ``sys``, ``time``, ...),
                         relative imports, ``from X import name`` for a name not in
                         :data:`MODULE_ATTRIBUTES` (e.g. ``functools.wraps``)
``forbidden-call``       a call of ``open``, ``eval``, ``exec``, ``compile``, ``__import__``,
                         ``getattr``/``setattr``/``delattr``, ``globals``/``locals``/``vars``,
                         ``input``, ``breakpoint``, ``help``, ``dir``, ``type``, ``object``,
                         ``super``, ``memoryview``, ``exit``/``quit`` (:data:`FORBIDDEN_CALLS`)
``forbidden-name``       any use of a name starting with ``__`` (``__builtins__``, ``__import__``,
                         ``__class__``...) or of a forbidden callable without calling it
``forbidden-attribute``  ``x._anything`` (dunders included) and the frame / code attributes
                         (``gi_frame``, ``f_globals``, ``f_back``, ``tb_frame``, ``co_code``, ...);
                         ``module.name`` of an allowed module for a name not in
                         :data:`MODULE_ATTRIBUTES`; a literal format string whose field reaches
                         an attribute or item (``'{0.__globals__}'.format(f)``, ``'{0[k]}'``)
``forbidden-call``       (also) ``.format`` / ``.format_map`` on anything but a string literal
``forbidden-construct``  any syntax not in :data:`ALLOWED_NODES` (an allow-list: ``class``, ``async``,
                         ``with``, type aliases, ... are refused), decorators
``forbidden-attribute``  (also) a class pattern's keyword attribute (``case str(format=f)``,
                         ``case C(__globals__=g)`` read ``subject.format``, ``subject.__globals__``)
``shadows-api``          a skill, assignment or parameter that rebinds an API function
=======================  ======================================================================

Format strings: ``str.format`` and ``str.format_map`` resolve ``{0.attr}`` and ``{0[key]}`` inside
C code, so a literal string would carry an attribute chain past the attribute rules above. Every
way to reach these two methods in a program passes through an attribute named ``format`` or
``format_map`` (``getattr``, ``vars``, dunders and ``type`` are refused), so the check refuses
that attribute unless its receiver is a string literal whose fields — nested format specs
included — are plain names or numbers. f-strings need no rule: their fields are expressions in the
syntax tree and are checked like any other code. ``format(value, spec)`` and ``%`` formatting do
not traverse attributes.

Allowed modules: only the names in :data:`MODULE_ATTRIBUTES` (``functools.update_wrapper`` copies
attributes named by strings and ``functools.singledispatch`` evaluates string annotations, so both
would bypass the rules above). The child imports proxy modules that hold only these names, so the
restriction also holds at run time when a module is reached through another name.

The check is conservative and syntactic; it is not the only defence: the child process also runs
with restricted builtins (no ``open``; ``__import__`` limited to the allow-list) and resource limits
(``ada.baselines.sandbox``). ``check_program`` never raises on bad input: a syntax error is a
violation of kind ``syntax-error``.
"""

from __future__ import annotations

import ast
import importlib
import string
import types
from dataclasses import dataclass
from typing import Iterable, Mapping

ALLOWED_MODULES: tuple[str, ...] = ("collections", "functools", "heapq", "itertools", "math")


def _public(module: str) -> frozenset[str]:
    m = importlib.import_module(module)
    return frozenset(n for n in dir(m) if not n.startswith("_") and not isinstance(getattr(m, n), types.ModuleType))


MODULE_ATTRIBUTES: Mapping[str, frozenset[str]] = types.MappingProxyType({
    "collections": frozenset({"ChainMap", "Counter", "OrderedDict", "defaultdict", "deque", "namedtuple"}),
    "functools": frozenset({"cache", "cmp_to_key", "lru_cache", "partial", "reduce"}),
    "heapq": frozenset({"heapify", "heappop", "heappush", "heappushpop", "heapreplace", "merge", "nlargest",
                        "nsmallest"}),
    "itertools": _public("itertools"),  # C functions and iterator types only
    "math": _public("math"),            # C functions and float constants only
})
"""The names a program may use of each allowed module (the child's proxy modules hold only these)."""

FORMAT_METHODS: frozenset[str] = frozenset({"format", "format_map"})

FORBIDDEN_CALLS: frozenset[str] = frozenset({
    "open", "eval", "exec", "compile", "__import__", "getattr", "setattr", "delattr", "hasattr",
    "globals", "locals", "vars", "input", "breakpoint", "help", "dir", "type", "object", "super",
    "memoryview", "exit", "quit", "classmethod", "staticmethod", "property",
})

FORBIDDEN_ATTRIBUTES: frozenset[str] = frozenset({
    "gi_frame", "gi_code", "gi_yieldfrom", "cr_frame", "cr_code", "cr_await", "ag_frame", "ag_code",
    "f_back", "f_globals", "f_locals", "f_builtins", "f_code", "f_trace", "tb_frame", "tb_next",
    "co_code", "co_consts", "co_names", "func_globals", "func_code", "mro",
})


ALLOWED_NODES: frozenset[type] = frozenset({
    # statements
    ast.Module, ast.Expr, ast.Assign, ast.AugAssign, ast.AnnAssign, ast.For, ast.While, ast.If, ast.Break,
    ast.Continue, ast.Pass, ast.Return, ast.FunctionDef, ast.Try, ast.ExceptHandler, ast.Raise, ast.Assert,
    ast.Delete, ast.Import, ast.ImportFrom, ast.alias, ast.Global, ast.Nonlocal,
    # match statements: their class patterns' keyword attributes are checked like attributes
    ast.Match, ast.match_case, ast.MatchValue, ast.MatchSingleton, ast.MatchSequence, ast.MatchMapping,
    ast.MatchClass, ast.MatchStar, ast.MatchAs, ast.MatchOr,
    # expressions
    ast.Name, ast.Constant, ast.Attribute, ast.Subscript, ast.Slice, ast.Call, ast.keyword, ast.Starred,
    ast.BinOp, ast.UnaryOp, ast.BoolOp, ast.Compare, ast.IfExp, ast.NamedExpr, ast.Lambda, ast.arguments, ast.arg,
    ast.List, ast.Tuple, ast.Set, ast.Dict, ast.ListComp, ast.SetComp, ast.DictComp, ast.GeneratorExp,
    ast.comprehension, ast.JoinedStr, ast.FormattedValue, ast.Yield, ast.YieldFrom,
    # contexts and operators
    ast.Load, ast.Store, ast.Del,
    ast.Add, ast.Sub, ast.Mult, ast.Div, ast.FloorDiv, ast.Mod, ast.Pow, ast.MatMult, ast.LShift, ast.RShift,
    ast.BitOr, ast.BitXor, ast.BitAnd, ast.UAdd, ast.USub, ast.Not, ast.Invert, ast.And, ast.Or,
    ast.Eq, ast.NotEq, ast.Lt, ast.LtE, ast.Gt, ast.GtE, ast.Is, ast.IsNot, ast.In, ast.NotIn,
})
"""The syntax a program may use: an allow-list (what may appear), so a construct a future Python
adds, or one this check has no rule for, is refused rather than let through. Not here: ``class``,
``async`` and ``await``, ``with``, decorators (refused where they appear), type aliases and
parameters. Every allowed node still meets the name, attribute and call rules."""


@dataclass(frozen=True, slots=True)
class Violation:
    kind: str
    detail: str
    line: int = 0

    def __str__(self) -> str:
        return f"{self.kind}: line {self.line}: {self.detail}" if self.line else f"{self.kind}: {self.detail}"


def format_problem(fmt: str) -> str | None:
    """Why the literal format string ``fmt`` may not be used with ``.format`` / ``.format_map``: a
    replacement field (nested format specs included) that reaches an attribute or an item
    (``{0.x}``, ``{a[k]}``), or a malformed string; None if every field is a plain name or number."""
    try:
        parts = list(string.Formatter().parse(fmt))
    except ValueError as e:
        return f"malformed format string ({e})"
    for _, name, spec, _ in parts:
        if name is not None and ("." in name or "[" in name):
            return f"format field {{{name}}} reaches an attribute or item"
        if spec:
            nested = format_problem(spec)
            if nested is not None:
                return nested
    return None


class _Checker(ast.NodeVisitor):
    def __init__(self, api_names: frozenset[str], modules: Mapping[str, str]):
        self.api = api_names
        self.modules = modules  # local name -> allowed module it was imported as
        self.out: list[Violation] = []

    def add(self, kind: str, detail: str, node: ast.AST) -> None:
        self.out.append(Violation(kind, detail, getattr(node, "lineno", 0)))

    def visit(self, node: ast.AST) -> None:
        # a refused node without a line (``withitem``) is a part of a refused parent, reported there
        if type(node) not in ALLOWED_NODES and type(node) not in _OWN_RULE and hasattr(node, "lineno"):
            self.add("forbidden-construct", _construct_name(node), node)
        super().visit(node)

    def _attribute_name(self, attr: str, node: ast.AST, *, receiver_is_literal: bool = False) -> None:
        """The rules every attribute *name* meets, however it is reached (``x.attr`` or a class
        pattern's ``Cls(attr=...)``, which reads ``subject.attr``)."""
        if attr.startswith("_"):
            self.add("forbidden-attribute", f".{attr}", node)
        elif attr in FORBIDDEN_ATTRIBUTES:
            self.add("forbidden-attribute", f".{attr}", node)
        elif attr in FORMAT_METHODS and not receiver_is_literal:
            self.add("forbidden-call", f".{attr} of something other than a string literal", node)

    # imports
    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            if alias.name not in ALLOWED_MODULES:
                self.add("forbidden-import", f"import {alias.name}", node)
            self._bind(alias.asname or alias.name.split(".")[0], node)

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        mod = node.module or ""
        if node.level or mod not in ALLOWED_MODULES:
            self.add("forbidden-import", f"from {'.' * node.level}{mod} import ...", node)
        for alias in node.names:
            if alias.name == "*":
                self.add("forbidden-import", f"from {mod} import *", node)
            elif alias.name.startswith("_"):
                self.add("forbidden-name", f"imports private name {alias.name}", node)
            elif mod in MODULE_ATTRIBUTES and alias.name not in MODULE_ATTRIBUTES[mod]:
                self.add("forbidden-import", f"from {mod} import {alias.name}", node)
            self._bind(alias.asname or alias.name, node)

    # names, attributes, calls
    def visit_Name(self, node: ast.Name) -> None:
        if node.id.startswith("__"):
            self.add("forbidden-name", node.id, node)
        elif node.id in FORBIDDEN_CALLS:
            self.add("forbidden-call" if isinstance(getattr(node, "_ada_parent", None), ast.Call) else "forbidden-name",
                     node.id, node)
        if isinstance(node.ctx, (ast.Store, ast.Del)):
            self._bind(node.id, node)

    def visit_Attribute(self, node: ast.Attribute) -> None:
        if node.attr in FORMAT_METHODS:
            self._format_method(node)
        else:
            self._attribute_name(node.attr, node)
        if isinstance(node.value, ast.Name) and node.value.id in self.modules:
            mod = self.modules[node.value.id]
            if node.attr not in MODULE_ATTRIBUTES[mod]:
                self.add("forbidden-attribute", f"{mod}.{node.attr} (not among the module's allowed names)", node)
        self.generic_visit(node)

    def _format_method(self, node: ast.Attribute) -> None:
        receiver = node.value
        if not (isinstance(receiver, ast.Constant) and isinstance(receiver.value, str)):
            self.add("forbidden-call", f".{node.attr} of something other than a string literal", node)
            return
        problem = format_problem(receiver.value)
        if problem is not None:
            self.add("forbidden-attribute", problem, node)

    def visit_Call(self, node: ast.Call) -> None:
        if isinstance(node.func, ast.Name):
            node.func._ada_parent = node  # type: ignore[attr-defined]
        self.generic_visit(node)

    # definitions
    def _bind(self, name: str, node: ast.AST) -> None:
        if name in self.api:
            self.add("shadows-api", f"rebinds API function {name}", node)

    def _function(self, node: ast.FunctionDef | ast.Lambda) -> None:
        if isinstance(node, ast.FunctionDef):
            if node.name.startswith("__"):
                self.add("forbidden-name", node.name, node)
            self._bind(node.name, node)
            if node.decorator_list:
                self.add("forbidden-construct", f"decorator on {node.name}", node)
        a = node.args
        for arg in a.posonlyargs + a.args + a.kwonlyargs + [x for x in (a.vararg, a.kwarg) if x is not None]:
            if arg.arg.startswith("__"):
                self.add("forbidden-name", arg.arg, node)
            self._bind(arg.arg, node)
        self.generic_visit(node)

    def visit_FunctionDef(self, node: ast.FunctionDef) -> None:
        self._function(node)

    def visit_Lambda(self, node: ast.Lambda) -> None:
        self._function(node)

    def visit_AsyncFunctionDef(self, node: ast.AsyncFunctionDef) -> None:
        self.add("forbidden-construct", f"async def {node.name}", node)

    def visit_ClassDef(self, node: ast.ClassDef) -> None:
        self.add("forbidden-construct", f"class {node.name}", node)

    def visit_Await(self, node: ast.Await) -> None:
        self.add("forbidden-construct", "await", node)
        self.generic_visit(node)

    def visit_Global(self, node: ast.Global) -> None:
        for n in node.names:
            if n.startswith("__"):
                self.add("forbidden-name", n, node)
            self._bind(n, node)

    def visit_Nonlocal(self, node: ast.Nonlocal) -> None:
        for n in node.names:
            if n.startswith("__"):
                self.add("forbidden-name", n, node)

    def visit_MatchClass(self, node: ast.MatchClass) -> None:
        # ``case C(attr=p)`` reads ``subject.attr``: the attribute rules apply to each keyword
        for attr in node.kwd_attrs:
            self._attribute_name(attr, node)
        self.generic_visit(node)

    def visit_MatchAs(self, node: ast.MatchAs) -> None:
        if node.name:
            if node.name.startswith("__"):
                self.add("forbidden-name", node.name, node)
            self._bind(node.name, node)
        self.generic_visit(node)

    def visit_MatchStar(self, node: ast.MatchStar) -> None:
        if node.name:
            self._bind(node.name, node)

    def visit_MatchMapping(self, node: ast.MatchMapping) -> None:
        if node.rest:
            self._bind(node.rest, node)
        self.generic_visit(node)

    def visit_ExceptHandler(self, node: ast.ExceptHandler) -> None:
        if node.name:
            self._bind(node.name, node)
        self.generic_visit(node)


_OWN_RULE = (ast.ClassDef, ast.AsyncFunctionDef, ast.Await)  # refused by their own visit_ method, by name


def _construct_name(node: ast.AST) -> str:
    names = {ast.ClassDef: "class", ast.AsyncFunctionDef: "async def", ast.Await: "await", ast.With: "with",
             ast.AsyncWith: "async with", ast.AsyncFor: "async for"}
    return names.get(type(node), f"{type(node).__name__} (not among the allowed constructs)")


def _module_names(tree: ast.AST) -> dict[str, str]:
    """Local names bound to allowed modules by ``import`` anywhere in the program."""
    out: dict[str, str] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name in MODULE_ATTRIBUTES:
                    out[alias.asname or alias.name] = alias.name
    return out


def check_program(source: str, api_names: Iterable[str] = ()) -> tuple[Violation, ...]:
    """Every violation in ``source`` (empty tuple: the program may run), in line order."""
    try:
        tree = ast.parse(source)
    except SyntaxError as e:
        return (Violation("syntax-error", e.msg or "invalid syntax", e.lineno or 0),)
    except (ValueError, RecursionError, MemoryError) as e:
        return (Violation("syntax-error", str(e)[:200]),)
    try:
        checker = _Checker(frozenset(api_names), _module_names(tree))
        checker.visit(tree)
    except RecursionError:
        return (Violation("forbidden-construct", "nesting too deep to check"),)
    seen: set[tuple[str, str, int]] = set()
    out = []
    for v in sorted(checker.out, key=lambda v: (v.line, v.kind, v.detail)):
        key = (v.kind, v.detail, v.line)
        if key not in seen:
            seen.add(key)
            out.append(v)
    return tuple(out)


__all__ = ["ALLOWED_MODULES", "FORBIDDEN_ATTRIBUTES", "FORBIDDEN_CALLS", "FORMAT_METHODS", "MODULE_ATTRIBUTES",
           "Violation", "check_program", "format_problem"]
