"""The Code Policy baseline on a PDDL world: a generic program API, and plans as programs.

**The API** (``world_class(domain)``, a ``code_api.World`` subclass per domain, named
``pddl:<domain>``): every primitive action — every action of the ground-truth domain — becomes one
function, ``pick-up ?x`` -> ``pick_up(x)``, its parameters named after the action's (``?loc-from``
-> ``loc_from``; a Python keyword or an API name gets a trailing ``_``), its docstring the action's
signature with the parameters' types. The docstrings name no precondition or effect: the baseline
knows which actions exist and what they take, as an agent given an action API would, never the
ground-truth operators. The queries read the current state: ``objects()``, ``objects_of_type(t)``,
``type_of(name)``, ``facts()``, ``facts_about(name)`` and ``holds(predicate, *args)``.

In the sandbox's child the world is rebuilt from its ``WorldSpec`` (``("domain", Domain),
("problem", Problem)``, both picklable): ``code_api.make_world`` builds the class from the spec's
domain when its name is not registered in that process.

**Plans as programs** (``program_from_plan``), for the simulated responder (a TEST DOUBLE): a
high-level step of operator ``NAME`` or a candidate ``NAME_k`` becomes the call of ``NAME``'s
primitive-action function with the step's arguments; steps of names that are not primitive actions
are skipped. The programs define no skills, so of the responder's error modes those that rewrite a
skill (``infinite_loop``, ``forbidden_import``, ``syntax_error``) or a mine/craft call
(``wrong_tool_or_station``) find nothing to change on a PDDL world and are not applied.
"""

from __future__ import annotations

import inspect
import keyword
import re
from functools import lru_cache
from typing import Any, Collection, Mapping, Sequence

from ada.baselines.code_api import ActionError, World, WorldSpec
from ada.baselines.minecraft_code import Call, Program, bound_steps, quote
from ada.core.domain import Domain, Library, Operator
from ada.core.problem import PlanStep, Problem

API_PREFIX = "pddl:"
QUERIES = ("objects", "objects_of_type", "type_of", "facts", "facts_about", "holds")


def python_name(name: str, taken: Collection[str] = ()) -> str:
    """A Python identifier for a PDDL name: ``pick-up`` -> ``pick_up``, ``?loc-from`` -> ``loc_from``;
    keywords, names in ``taken`` and a leading digit get a fix (``from_``, ``_`` never leads)."""
    n = re.sub(r"[^0-9a-zA-Z_]", "_", name.lstrip("?")).strip("_") or "x"
    if n[0].isdigit():
        n = "a" + n
    while keyword.iskeyword(n) or n in taken:
        n += "_"
    return n


def api_name(domain: Domain) -> str:
    """``pddl:<domain name>@<digest>``: the digest of the domain's text keeps two domains of one
    name apart."""
    import hashlib

    return f"{API_PREFIX}{domain.name}@{hashlib.sha256(domain.to_pddl().encode()).hexdigest()[:8]}"


def function_names(actions: Domain | Library) -> dict[str, str]:
    """Action name -> its API function name (deterministic, collision-free)."""
    taken = set(QUERIES)
    out: dict[str, str] = {}
    for op in (actions.library if isinstance(actions, Domain) else actions):
        n = python_name(op.name, taken)
        taken.add(n)
        out[op.name] = n
    return out


class PDDLCodeWorld(World):
    """Base of the per-domain API classes (see the module docstring)."""

    api_name = "pddl"
    QUERIES = QUERIES
    ACTIONS: tuple[str, ...] = ()

    def __init__(self, domain: Domain, problem: Problem, max_actions: int = 1000):
        from ada.envs.pddl.simulator import PDDLSimulator

        super().__init__(PDDLSimulator(domain, problem), max_actions)
        self._domain = domain

    # -- queries
    def objects(self) -> dict:
        """Object name -> type, for every object of the task (and the domain's constants)."""
        return dict(self._sim.objects(self._state))

    def objects_of_type(self, type_name: str) -> list:
        """The objects of type ``type_name`` or one of its subtypes, in the task's order."""
        t = _name(type_name)
        vocab = self._domain.vocabulary
        return [o for o, ot in self._sim.objects(self._state).items() if ot == t or vocab.is_subtype(ot, t)]

    def type_of(self, name: str) -> Any:
        """The type of an object, or None for an unknown name."""
        return self._sim.objects(self._state).get(_name(name))

    def facts(self) -> list:
        """Every true fact, as PDDL text such as ``"(on b1 b2)"``, sorted."""
        return sorted(a.to_pddl() for a in self._state)

    def facts_about(self, name: str) -> list:
        """The true facts that mention ``name``, sorted."""
        n = _name(name)
        return sorted(a.to_pddl() for a in self._state if n in a.args)

    def holds(self, predicate: str, *args: str) -> bool:
        """True if the fact ``(predicate args...)`` holds now, e.g. ``holds("on", "b1", "b2")``."""
        from ada.core.formula import Atom

        return Atom(_name(predicate), tuple(_name(a) for a in args)) in self._state


def _name(x: Any) -> str:
    if not isinstance(x, str):
        raise ActionError(f"expected a name (str), got {type(x).__name__}")
    return x


def _action_method(op: Operator, fn: str):
    taken = set(QUERIES) | {fn}
    params: list[str] = []
    for p in op.parameters:
        n = python_name(p.name, taken)
        taken.add(n)
        params.append(n)
    signature = " ".join(f"{p.name} - {p.type}" for p in op.parameters)

    def method(self, *args, **kwargs):
        if len(args) > len(params):
            raise ActionError(f"{fn}() takes {len(params)} arguments ({', '.join(params)}), got {len(args)}")
        values = dict(zip(params, args))
        for k, v in kwargs.items():
            if k not in params or k in values:
                raise ActionError(f"{fn}(): unexpected or repeated argument {k!r}")
            values[k] = v
        missing = [p for p in params if p not in values]
        if missing:
            raise ActionError(f"{fn}(): missing argument(s) {', '.join(missing)}")
        return self._do(PlanStep(op.name, tuple(_name(values[p]) for p in params)))

    method.__name__ = method.__qualname__ = fn
    method.__doc__ = (f"The primitive action ({op.name}{' ' + signature if signature else ''}); "
                      f"raises ActionError when it is not possible in the current state.")
    method.__signature__ = inspect.Signature(  # type: ignore[attr-defined]
        [inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD)]
        + [inspect.Parameter(p, inspect.Parameter.POSITIONAL_OR_KEYWORD) for p in params])
    return method


@lru_cache(maxsize=32)
def world_class(domain: Domain) -> type[PDDLCodeWorld]:
    """The API class of ``domain`` (cached; registered in ``code_api.WORLDS`` by ``register``)."""
    names = function_names(domain)
    attrs: dict[str, Any] = {"api_name": api_name(domain), "ACTIONS": tuple(names[o.name] for o in domain.library),
                             "__doc__": f"PDDL world {domain.name}: the primitive actions of its domain; "
                                        f"queries read the current state (facts as PDDL text)."}
    for op in domain.library:
        attrs[names[op.name]] = _action_method(op, names[op.name])
    return type(f"PDDLCodeWorld_{python_name(domain.name)}", (PDDLCodeWorld,), attrs)


def register(domain: Domain) -> str:
    """Register ``domain``'s API class in ``code_api.WORLDS``; returns its API name."""
    from ada.baselines.code_api import WORLDS

    cls = world_class(domain)
    WORLDS[cls.api_name] = cls
    return cls.api_name


def world_spec(simulator) -> WorldSpec:
    """The ``WorldSpec`` of a ``PDDLSimulator`` (its API class registered in this process)."""
    return WorldSpec(register(simulator.domain), (("domain", simulator.domain), ("problem", simulator.problem)))


def class_for_spec(spec: WorldSpec) -> type[PDDLCodeWorld]:
    """The API class for a spec whose name is not registered (the sandbox's child process)."""
    domain = spec.kwargs().get("domain")
    if not isinstance(domain, Domain):
        raise KeyError(f"no code API named {spec.api!r}: a PDDL world spec needs its domain")
    return world_class(domain)


# ----------------------------------------------------------------------------- plans as programs


def program_from_plan(plan: Sequence[PlanStep], library: Library, functions: Mapping[str, str] | None = None) -> Program:
    """The program for ``plan`` (module docstring): one primitive-action call per step, with the
    step's arguments in the operator's parameter order. ``functions``: action name -> API function
    (default: ``function_names`` of ``library``, which must then be the ground-truth library)."""
    names = functions if functions is not None else function_names(library)
    program = Program()
    for base, b, _ in bound_steps(plan, library):
        fn = names.get(base)
        if fn is not None:
            program.calls.append(Call(fn, [quote(v) for v in b.values()]))
    return program


__all__ = ["API_PREFIX", "PDDLCodeWorld", "QUERIES", "api_name", "class_for_spec", "function_names",
           "program_from_plan", "python_name", "register", "world_class", "world_spec"]
