"""A planning task as this package holds it: typed STRIPS with negative preconditions, equality,
disjunction, quantifiers and conditional effects (the forms JSK's task files use), and its checks.

Formulas are nested tuples of lower-case strings, e.g. ('and', ('found', '?o'), ('not', ('at', '?s')));
a ground atom is a tuple ('at', 'fridge-front-spot').  Readers (pddl_reader for PDDL text,
roseus_task for JSK's EusLisp scripts) build it; up_task hands it to unified-planning.
"""
from dataclasses import dataclass, field
from typing import Dict, FrozenSet, List, Tuple

FAILURE_SUFFIX = "_f"  # JSK's name for what happens when the action of that name fails
CONNECTIVES = ("and", "or", "not", "imply", "when", "forall", "exists", "=")


class PddlError(ValueError):
    """A domain or problem that cannot be used; the message names the file and what is wrong."""


@dataclass
class Action:
    name: str
    parameters: List[Tuple[str, str]]  # (?var, type)
    precondition: tuple
    effect: tuple


@dataclass
class Domain:
    name: str
    types: Dict[str, str]  # type -> parent type ("object" -> None)
    predicates: Dict[str, List[Tuple[str, str]]]
    actions: Dict[str, Action]
    constants: List[Tuple[str, str]] = field(default_factory=list)
    requirements: List[str] = field(default_factory=list)
    source: str = "<memory>"

    def failure_action(self, name):
        return self.actions.get(name + FAILURE_SUFFIX)

    def planning_actions(self):
        """The actions the planner may use: failure siblings describe outcomes, not choices."""
        return {n: a for n, a in self.actions.items() if not n.endswith(FAILURE_SUFFIX)}


@dataclass
class Problem:
    name: str
    domain: Domain
    objects: List[Tuple[str, str]]
    init: FrozenSet[tuple]
    goal: tuple
    failed_nodes: List[str] = field(default_factory=list)
    source: str = "<memory>"

    def all_objects(self):
        return self.domain.constants + self.objects


def default_failed_nodes(domain):
    """Without JSK's *failed-nodes*: every action that has a `_f` sibling can fail."""
    return [name for name in domain.planning_actions() if domain.failure_action(name) is not None]


def typed_list(items, where):
    """PDDL's `?a ?b - type ?c` (untyped: object) as [(name, type)]."""
    out, pending, i = [], [], 0
    items = [str(x) for x in items]
    while i < len(items):
        if items[i] == "-":
            if i + 1 >= len(items):
                raise PddlError(f"{where}: '-' with no type after it")
            out += [(name, items[i + 1]) for name in pending]
            pending, i = [], i + 2
        else:
            pending.append(items[i])
            i += 1
    return out + [(name, "object") for name in pending]


def complete_types(domain):
    """Every parent type named is a type, and every chain ends at object."""
    for type_name in list(domain.types.values()):
        if type_name is not None and type_name != "object" and type_name not in domain.types:
            domain.types[type_name] = "object"
    domain.types["object"] = None


def promote_undeclared_constants(problem):
    """Objects the domain's actions name but only the problem declares become the domain's constants,
    as FF (JSK's planner) accepts and PDDL's :constants says."""
    domain = problem.domain
    named = set()
    for action in domain.actions.values():
        named |= constants_in(action.precondition) | constants_in(action.effect)
    declared = {name for name, _ in domain.constants}
    moved = [(name, kind) for name, kind in problem.objects if name in named and name not in declared]
    domain.constants += moved
    problem.objects = [(name, kind) for name, kind in problem.objects if (name, kind) not in moved]
    return [name for name, _ in moved]


def constants_in(formula):
    """The object names (not ?variables) a formula uses as arguments."""
    if not isinstance(formula, tuple) or not formula:
        return set()
    head = formula[0]
    if head in ("forall", "exists"):
        return constants_in(formula[2])
    if head in ("and", "or", "not", "imply", "when"):
        return set().union(*(constants_in(part) for part in formula[1:]))
    return {arg for arg in formula[1:] if isinstance(arg, str) and not arg.startswith("?")}


# ---------------------------------------------------------------------- checks

def validate(problem):
    domain = problem.domain
    names = {name for name, _ in problem.all_objects()}
    for name, kind in problem.all_objects():
        if kind not in domain.types:
            raise PddlError(f"{problem.source}: object '{name}' has unknown type '{kind}'")
    for atom in problem.init:
        _check_atom(atom, domain, problem.source, "init", names)
    _check_formula(problem.goal, domain, "goal", set(), problem.source, names)
    for name in problem.failed_nodes:
        if name not in domain.actions:
            raise PddlError(f"{problem.source}: failed node '{name}' is not an action of domain '{domain.name}'")
    for action in domain.actions.values():
        variables = {v for v, _ in action.parameters}
        for variable, kind in action.parameters:
            if kind not in domain.types:
                raise PddlError(f"{domain.source}: action {action.name}: parameter {variable} has unknown type '{kind}'")
        _check_formula(action.precondition, domain, f"action {action.name} precondition", variables, domain.source,
                       names)
        _check_formula(action.effect, domain, f"action {action.name} effect", variables, domain.source, names)


def _check_atom(atom, domain, source, where, names=None):
    if atom[0] not in domain.predicates:
        raise PddlError(f"{source}: {where}: unknown predicate '{atom[0]}' in {_text(atom)}")
    if len(atom) - 1 != len(domain.predicates[atom[0]]):
        raise PddlError(f"{source}: {where}: '{atom[0]}' takes {len(domain.predicates[atom[0]])} arguments, "
                        f"got {len(atom) - 1}")
    if names is not None:
        for arg in atom[1:]:
            if not arg.startswith("?") and arg not in names:
                raise PddlError(f"{source}: {where}: unknown object '{arg}' in {_text(atom)}")


def _check_formula(formula, domain, where, variables, source, names):
    head = formula[0] if formula else "and"
    if head in ("and", "or", "not", "imply"):
        for part in formula[1:]:
            _check_formula(part, domain, where, variables, source, names)
    elif head == "when":
        _check_formula(formula[1], domain, where, variables, source, names)
        _check_formula(formula[2], domain, where, variables, source, names)
    elif head in ("forall", "exists"):
        bound = typed_list(formula[1], where)
        for variable, kind in bound:
            if kind not in domain.types:
                raise PddlError(f"{source}: {where}: {variable} has unknown type '{kind}'")
        _check_formula(formula[2], domain, where, variables | {v for v, _ in bound}, source, names)
    elif head == "=":
        if len(formula) != 3:
            raise PddlError(f"{source}: {where}: (= a b) takes two arguments")
        _check_arguments(formula, where, variables, source, names)
    else:
        _check_atom(formula, domain, source, where, names)
        _check_arguments(formula, where, variables, source, names)


def _check_arguments(formula, where, variables, source, names):
    for arg in formula[1:]:
        if arg.startswith("?") and arg not in variables:
            raise PddlError(f"{source}: {where}: variable '{arg}' is not a parameter")
        if not arg.startswith("?") and arg not in names:
            raise PddlError(f"{source}: {where}: '{arg}' is neither a parameter nor a declared object or constant")


def _text(formula):
    if isinstance(formula, tuple):
        return "(" + " ".join(_text(item) for item in formula) + ")"
    return formula
