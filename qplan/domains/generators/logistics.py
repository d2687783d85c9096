"""Logistics problems: 2-3 cities, 1-2 locations each (the first is the airport),
one truck per city, 1-2 airplanes, 1-3 packages. Names follow PlanBench (c0, l0-1, t0, a0, p0)."""

from __future__ import annotations

import random

from qplan.domains.generators import GeneratedProblem, pddl_problem


def generate(rng: random.Random, index: int) -> GeneratedProblem:
    cities = rng.choice([2, 2, 3])
    per_city = rng.choice([1, 2])
    planes = rng.choice([1, 1, 2])
    packages = rng.choice([1, 2, 2, 3])
    city_names = [f"c{c}" for c in range(cities)]
    locations = {c: [f"l{c}-{i}" for i in range(per_city)] for c in range(cities)}
    airports = [locations[c][0] for c in range(cities)]
    others = [loc for c in range(cities) for loc in locations[c][1:]]
    all_locations = [loc for c in range(cities) for loc in locations[c]]
    trucks = [f"t{c}" for c in range(cities)]
    plane_names = [f"a{i}" for i in range(planes)]
    package_names = [f"p{i}" for i in range(packages)]

    init = [f"(in-city {loc} c{c})" for c in range(cities) for loc in locations[c]]
    init += [f"(at t{c} {rng.choice(locations[c])})" for c in range(cities)]
    init += [f"(at {a} {rng.choice(airports)})" for a in plane_names]
    start = {p: rng.choice(all_locations) for p in package_names}
    init += [f"(at {p} {loc})" for p, loc in start.items()]
    goal = []
    for p in package_names:
        goal.append(f"(at {p} {rng.choice([loc for loc in all_locations if loc != start[p]])})")
    name = f"logistics-c{cities}-l{per_city}-a{planes}-p{packages}-{index:03d}"
    objects = [(city_names, "city"), (trucks, "truck"), (plane_names, "airplane"),
               (airports, "airport"), (package_names, "package")]
    if others:
        objects.insert(4, (others, "location"))
    return GeneratedProblem(name, pddl_problem(name, "logistics", objects, init, goal),
                            {"cities": cities, "locations_per_city": per_city,
                             "airplanes": planes, "packages": packages})
