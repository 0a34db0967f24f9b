"""PDDL text -> core types, tolerant of LLM output and of the reference domains' quirks.

Accepted beyond strict PDDL: sections in any order (``:constants`` after ``:predicates``), a
declared type named ``object``, missing ``:typing``, chatter and code fences around a block,
keywords in any case, action costs (read and ignored: ``ada.pddl.costs``). Everything else fails with ``ParseError`` (line, column, offending text);
valid PDDL outside ada's language (e.g. ``forall`` in an effect) fails with ``UnsupportedPDDL``.
"""

from __future__ import annotations

from ada.core.domain import Domain, Library, Operator, Predicate, TypeDecl, Vocabulary
from ada.core.formula import TRUE, And, Atom, Exists, Forall, Formula, Literal, Not, Or, Param
from ada.core.problem import Plan, PlanStep, Problem
from ada.errors import ParseError, UnsupportedPDDL
from ada.pddl.costs import is_cost_increase, is_function_value
from ada.pddl.sexpr import SExpr, SList, Token, find_blocks, parse_sexprs

DEFAULT_TYPE = "object"


def _err(msg: str, node: SExpr | None, source: str = "", cls=ParseError) -> ParseError:
    if node is None:
        return cls(msg, source=source)
    text = node.text if isinstance(node, Token) else _render(node)
    return cls(msg, line=node.line, column=node.column, text=text[:80], source=source)


def _render(node: SExpr) -> str:
    if isinstance(node, Token):
        return node.text
    return "(" + " ".join(_render(x) for x in node.items) + ")"


def _kw(node: SExpr) -> str | None:
    return node.text.lower() if isinstance(node, Token) else None


def _name(node: SExpr, what: str, source: str) -> str:
    if not isinstance(node, Token) or node.text in ("(", ")"):
        raise _err(f"expected {what}", node, source)
    return node.text


def _single(text: str, source: str) -> SList:
    exprs = [e for e in parse_sexprs(text, source) if isinstance(e, SList)]
    if not exprs:
        raise ParseError("no parenthesised expression found", source=source, text=text.strip()[:80])
    return exprs[0]


# --------------------------------------------------------------------------- typed lists


EITHER = "either:"
"""Prefix of a placeholder type ``either:a,b`` that ``parse_typed_list(allow_either=True)`` returns for
``(either a b)``; ``parse_domain`` replaces it by the members' nearest common ancestor."""


def parse_typed_list(items: tuple[SExpr, ...], source: str = "", default: str = DEFAULT_TYPE, *,
                     allow_either: bool = False) -> tuple[Param, ...]:
    """``?a ?b - t1 ?c - t2 ?d`` -> params (untyped ones get ``default``). ``(either a b)`` types:
    a placeholder ``either:a,b`` when ``allow_either`` (predicate declarations), else
    ``UnsupportedPDDL``."""
    out: list[Param] = []
    pending: list[str] = []
    i = 0
    while i < len(items):
        it = items[i]
        if isinstance(it, SList):
            raise _err("unexpected list in typed list", it, source)
        if it.text == "-":
            if i + 1 >= len(items):
                raise _err("'-' without a type", it, source)
            t = items[i + 1]
            if isinstance(t, SList):
                if t.items and _kw(t.items[0]) == "either":
                    members = t.items[1:]
                    if not allow_either:
                        raise _err("'either' types are supported in predicate declarations only (there they "
                                   "stand for the members' nearest common type), not here", t, source, UnsupportedPDDL)
                    if not members or any(not isinstance(m, Token) for m in members):
                        raise _err("(either ...) needs type names", t, source)
                    type_name = EITHER + ",".join(m.text for m in members)
                else:
                    raise _err("expected a type name", t, source)
            else:
                type_name = t.text
            if not pending:
                raise _err("type without names", it, source)
            out.extend(Param(n, type_name) for n in pending)
            pending = []
            i += 2
            continue
        pending.append(it.text)
        i += 1
    out.extend(Param(n, default) for n in pending)
    return tuple(out)


# --------------------------------------------------------------------------- formulas


def formula_from_sexpr(node: SExpr, source: str = "") -> Formula:
    if isinstance(node, Token):
        raise _err("expected a formula in parentheses", node, source)
    if not node.items:
        return TRUE
    head = node.items[0]
    kw = _kw(head)
    rest = node.items[1:]
    if kw == "and":
        return And(tuple(formula_from_sexpr(x, source) for x in rest))
    if kw == "or":
        return Or(tuple(formula_from_sexpr(x, source) for x in rest))
    if kw == "not":
        if len(rest) != 1:
            raise _err("'not' takes exactly one formula", node, source)
        return Not(formula_from_sexpr(rest[0], source))
    if kw in ("exists", "forall"):
        if len(rest) != 2 or not isinstance(rest[0], SList):
            raise _err(f"'{kw}' needs a variable list and a body", node, source)
        variables = parse_typed_list(rest[0].items, source)
        for v in variables:
            if not v.name.startswith("?"):
                raise _err("quantified variable must start with '?'", rest[0], source)
        body = formula_from_sexpr(rest[1], source)
        return Exists(variables, body) if kw == "exists" else Forall(variables, body)
    if kw in ("imply", "when"):
        raise _err(f"'{kw}' is not supported", node, source, UnsupportedPDDL)
    if isinstance(head, SList):
        raise _err("expected a predicate name", head, source)
    if head.text.startswith(":"):
        raise _err("unexpected keyword where a formula was expected", head, source)
    args = []
    for a in rest:
        if isinstance(a, SList):
            raise _err("nested term (functions are not supported)", a, source, UnsupportedPDDL)
        args.append(a.text)
    return Atom(head.text, tuple(args))


def effects_from_sexpr(node: SExpr, source: str = "") -> tuple[Literal, ...]:
    if isinstance(node, Token):
        raise _err("expected an effect in parentheses", node, source)
    if not node.items:
        return ()
    kw = _kw(node.items[0])
    if is_cost_increase(node):
        return ()  # an action cost: read and ignored (ada.pddl.costs)
    if kw == "and":
        out: list[Literal] = []
        for x in node.items[1:]:
            out.extend(effects_from_sexpr(x, source))
        return tuple(out)
    if kw in ("forall", "when", "increase", "decrease", "assign", "scale-up", "scale-down", "or", "exists"):
        raise _err(f"'{kw}' in an effect is not supported", node, source, UnsupportedPDDL)
    f = formula_from_sexpr(node, source)
    if isinstance(f, Atom):
        return (Literal(f, True),)
    if isinstance(f, Not) and isinstance(f.arg, Atom):
        return (Literal(f.arg, False),)
    raise _err("effects must be literals", node, source, UnsupportedPDDL)


def parse_formula(text: str, source: str = "") -> Formula:
    """One goal/precondition formula; ``(:goal F)`` wrappers and chatter around it are accepted."""
    blocks = find_blocks(text, ":goal")
    if blocks:
        node = _single(blocks[0], source)
        if len(node.items) != 2:
            raise _err("(:goal ...) must contain exactly one formula", node, source)
        return formula_from_sexpr(node.items[1], source)
    return formula_from_sexpr(_single(text, source), source)


# --------------------------------------------------------------------------- operators


def operator_from_sexpr(node: SList, source: str = "") -> Operator:
    if not node.items or _kw(node.items[0]) != ":action":
        raise _err("expected (:action ...)", node, source)
    if len(node.items) < 2:
        raise _err("action without a name", node, source)
    name = _name(node.items[1], "an action name", source)
    params: tuple[Param, ...] = ()
    pre: Formula = TRUE
    eff: tuple[Literal, ...] = ()
    items = node.items[2:]
    i = 0
    seen: set[str] = set()
    while i < len(items):
        key = _kw(items[i])
        if key is None or not key.startswith(":"):
            raise _err("expected :parameters, :precondition or :effect", items[i], source)
        if key in seen:
            raise _err(f"duplicate {key}", items[i], source)
        seen.add(key)
        if i + 1 >= len(items):
            raise _err(f"{key} without a value", items[i], source)
        val = items[i + 1]
        if key == ":parameters":
            if not isinstance(val, SList):
                raise _err(":parameters needs a list", val, source)
            params = parse_typed_list(val.items, source)
            for p in params:
                if not p.name.startswith("?"):
                    raise _err(f"parameter {p.name!r} must start with '?'", val, source)
        elif key == ":precondition":
            pre = formula_from_sexpr(val, source)
        elif key == ":effect":
            eff = effects_from_sexpr(val, source)
        elif key in (":vars", ":duration", ":condition"):
            raise _err(f"{key} is not supported", items[i], source, UnsupportedPDDL)
        else:
            raise _err(f"unknown action section {key}", items[i], source)
        i += 2
    return Operator(name, params, pre, eff)


def parse_operator(text: str, source: str = "") -> Operator:
    """The first ``(:action ...)`` block in ``text`` (chatter, fences and comments around it are ignored)."""
    blocks = find_blocks(text, ":action")
    if not blocks:
        raise ParseError("no (:action ...) block found", source=source, text=text.strip()[:80])
    return operator_from_sexpr(_single(blocks[0], source), source)


def parse_operators(text: str, source: str = "") -> list[Operator]:
    """Every ``(:action ...)`` block in ``text``, in order."""
    return [operator_from_sexpr(_single(b, source), source) for b in find_blocks(text, ":action")]


# --------------------------------------------------------------------------- domains


def _sections(node: SList, kind: str, source: str) -> tuple[str, list[SList]]:
    items = node.items
    if not items or _kw(items[0]) != "define":
        raise _err("expected (define ...)", node, source)
    if len(items) < 2 or not isinstance(items[1], SList) or len(items[1].items) != 2 or _kw(items[1].items[0]) != kind:
        raise _err(f"expected ({kind} NAME) after define", items[1] if len(items) > 1 else node, source)
    name = _name(items[1].items[1], f"a {kind} name", source)
    sections = []
    for s in items[2:]:
        if not isinstance(s, SList) or not s.items or not (_kw(s.items[0]) or "").startswith(":"):
            raise _err("expected a (:section ...)", s, source)
        sections.append(s)
    return name, sections


def parse_domain(text: str, source: str = "") -> Domain:
    blocks = find_blocks(text, "define")
    if not blocks:
        raise ParseError("no (define (domain ...)) found", source=source, text=text.strip()[:80])
    node = _single(blocks[0], source)
    name, sections = _sections(node, "domain", source)
    requirements: tuple[str, ...] = ()
    types: list[TypeDecl] = []
    constants: tuple[Param, ...] = ()
    predicates: list[Predicate] = []
    ops: list[Operator] = []
    for s in sections:
        key = _kw(s.items[0])
        body = s.items[1:]
        if key == ":requirements":
            requirements = tuple(_name(b, "a requirement", source) for b in body)
        elif key == ":types":
            types.extend(TypeDecl(p.name, None if p.type == "__root__" else p.type)
                         for p in parse_typed_list(body, source, default="__root__"))
        elif key == ":constants":
            constants = constants + parse_typed_list(body, source)
        elif key == ":predicates":
            for b in body:
                if not isinstance(b, SList) or not b.items:
                    raise _err("expected a predicate declaration", b, source)
                pname = _name(b.items[0], "a predicate name", source)
                predicates.append(Predicate(pname, parse_typed_list(b.items[1:], source, allow_either=True)))
        elif key == ":action":
            ops.append(operator_from_sexpr(s, source))
        elif key == ":functions":
            continue  # used only as action costs, or refused where used otherwise (ada.pddl.costs)
        elif key in (":derived", ":durative-action", ":constraints"):
            raise _err(f"{key} is not supported", s, source, UnsupportedPDDL)
        else:
            raise _err(f"unknown domain section {key}", s, source)
    if any(x.type.startswith(EITHER) for p in predicates for x in p.params):
        predicates = _resolve_either(predicates, types)
    vocab = Vocabulary(name, tuple(types), constants, tuple(predicates), requirements)
    try:
        lib = Library(tuple(ops))
    except ValueError as e:
        raise ParseError(str(e), source=source) from None
    from ada.pddl.names import canonical_domain  # PDDL names are case-insensitive: one spelling each

    return canonical_domain(Domain(vocab, lib))


def _resolve_either(predicates: list[Predicate], types: list[TypeDecl]) -> list[Predicate]:
    """Each ``(either a b)`` argument type of a predicate becomes the nearest type both ``a`` and
    ``b`` descend from (IPC-2002 zenotravel: ``(at ?x - (either person aircraft) ?c - city)`` ->
    ``?x - object``). Planning does not change: a predicate's argument types constrain no action,
    only which atoms ``ada.pddl.check`` accepts, and it then accepts each member (and their common
    ancestor's other subtypes)."""
    vocab = Vocabulary("_", tuple(types))

    def common(names: list[str]) -> str:
        chains = [vocab.ancestors(n) + ((DEFAULT_TYPE,) if DEFAULT_TYPE not in vocab.ancestors(n) else ()) for n in names]
        return next((t for t in chains[0] if all(t in c for c in chains[1:])), DEFAULT_TYPE)

    return [Predicate(p.name, tuple(Param(x.name, common(x.type[len(EITHER):].split(","))
                                          if x.type.startswith(EITHER) else x.type) for x in p.params))
            for p in predicates]


# --------------------------------------------------------------------------- problems


def parse_problem(text: str, source: str = "") -> Problem:
    blocks = find_blocks(text, "define")
    if not blocks:
        raise ParseError("no (define (problem ...)) found", source=source, text=text.strip()[:80])
    node = _single(blocks[0], source)
    name, sections = _sections(node, "problem", source)
    domain_name = ""
    objects: tuple[Param, ...] = ()
    init: set[Atom] = set()
    goal: Formula | None = None
    for s in sections:
        key = _kw(s.items[0])
        body = s.items[1:]
        if key == ":domain":
            if len(body) != 1:
                raise _err("(:domain NAME) expected", s, source)
            domain_name = _name(body[0], "a domain name", source)
        elif key == ":objects":
            objects = objects + parse_typed_list(body, source)
        elif key == ":init":
            for b in body:
                if is_function_value(b):
                    continue  # (= (total-cost) 0), (= (road-length a b) 5): action costs, ignored
                f = formula_from_sexpr(b, source)
                if not isinstance(f, Atom):
                    raise _err("initial state facts must be atoms", b, source, UnsupportedPDDL)
                init.add(f)
        elif key == ":goal":
            if len(body) != 1:
                raise _err("(:goal ...) must contain exactly one formula", s, source)
            goal = formula_from_sexpr(body[0], source)
        elif key in (":requirements", ":metric"):
            continue  # the metric: action costs are ignored (ada.pddl.costs)
        elif key in (":constraints",):
            raise _err(f"{key} is not supported", s, source, UnsupportedPDDL)
        else:
            raise _err(f"unknown problem section {key}", s, source)
    if goal is None:
        raise _err("problem has no (:goal ...)", node, source)
    return Problem(name, domain_name, objects, frozenset(init), goal)


# --------------------------------------------------------------------------- plans


def parse_plan(text: str, source: str = "") -> Plan:
    """A plan as one ``(action arg ...)`` per step; chatter lines, comments and ``<END>`` are skipped."""
    steps: list[PlanStep] = []
    cut = text.find("<END>")
    body = text if cut < 0 else text[:cut]
    for e in parse_sexprs(body, source):
        if isinstance(e, Token):
            continue
        if not e.items or not isinstance(e.items[0], Token):
            raise _err("expected (action arg ...)", e, source)
        args = []
        for a in e.items[1:]:
            if isinstance(a, SList):
                raise _err("nested list in a plan step", a, source)
            args.append(a.text)
        steps.append(PlanStep(e.items[0].text, tuple(args)))
    return Plan(tuple(steps))


def parse_vocabulary(text: str, source: str = "") -> Vocabulary:
    """Only the vocabulary (types, constants, predicates) of a domain; its actions are not read.

    For reference domains whose actions are not valid PDDL (e.g. the ALFRED domain's ``forall``
    with a bare ``when``) but whose predicate vocabulary is what the learner writes operators over.
    """
    blocks = find_blocks(text, "define")
    if not blocks:
        raise ParseError("no (define (domain ...)) found", source=source, text=text.strip()[:80])
    node = _single(blocks[0], source)
    name, sections = _sections(node, "domain", source)
    kept = [s for s in sections if _kw(s.items[0]) in (":requirements", ":types", ":constants", ":predicates")]
    rebuilt = SList((node.items[0], node.items[1], *kept), node.line, node.column)
    return parse_domain(_render(rebuilt), source).vocabulary
