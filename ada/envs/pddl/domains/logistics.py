"""Seeded Logistics problems: ``c`` cities with ``l`` places each (one of them the airport), one
truck per city, ``a`` airplanes at random airports, ``p`` packages at random places; the goal
sends every package to a random other place (of any city)."""

from __future__ import annotations

import random

from ada.core.formula import And, Atom, Param
from ada.core.problem import Problem

DOMAIN = "logistics"


def problem(name: str, c: int, l: int, p: int, a: int, rng: random.Random) -> Problem:
    """Cities ``city1 ..``, airports ``city1-airport ..``, places ``city1-loc1 ..``, trucks
    ``truck1 ..`` (``truckK`` in ``cityK``), airplanes ``plane1 ..``, packages ``pkg1 ..``."""
    cities = [f"city{i}" for i in range(1, c + 1)]
    airports = {city: f"{city}-airport" for city in cities}
    locs = {city: [f"{city}-loc{j}" for j in range(1, l)] for city in cities}
    places = {city: [airports[city], *locs[city]] for city in cities}
    trucks = [f"truck{i}" for i in range(1, c + 1)]
    planes = [f"plane{i}" for i in range(1, a + 1)]
    pkgs = [f"pkg{i}" for i in range(1, p + 1)]
    all_places = [x for city in cities for x in places[city]]
    init: set[Atom] = set()
    for city in cities:
        init |= {Atom("in-city", (x, city)) for x in places[city]}
    for truck, city in zip(trucks, cities):
        init.add(Atom("at", (truck, rng.choice(places[city]))))
    for plane in planes:
        init.add(Atom("at", (plane, airports[rng.choice(cities)])))
    start = {pkg: rng.choice(all_places) for pkg in pkgs}
    init |= {Atom("at", (pkg, start[pkg])) for pkg in pkgs}
    goal = tuple(Atom("at", (pkg, rng.choice([x for x in all_places if x != start[pkg]]))) for pkg in pkgs)
    objects = (
        tuple(Param(x, "city") for x in cities)
        + tuple(Param(airports[city], "airport") for city in cities)
        + tuple(Param(x, "location") for city in cities for x in locs[city])
        + tuple(Param(x, "truck") for x in trucks)
        + tuple(Param(x, "airplane") for x in planes)
        + tuple(Param(x, "package") for x in pkgs)
    )
    return Problem(name, DOMAIN, objects, frozenset(init), And(goal))


__all__ = ["DOMAIN", "problem"]
