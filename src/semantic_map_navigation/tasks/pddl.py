"""PDDL domains and problems (STRIPS with typing, negative preconditions, equality, forall/when),
read from PDDL text or from JSK's EusLisp form, with the state semantics the transition graph needs.

Formulas are kept as nested tuples of lower-case strings, e.g. ('and', ('found', '?o'),
('not', ('at', '?s'))); a ground atom is a tuple ('at', 'fridge-front-spot').
"""
from dataclasses import dataclass, field
from itertools import product
from typing import Dict, FrozenSet, List, Tuple

from ..euslisp_compat.interpreter import Interpreter, truthy
from ..euslisp_compat.sexpr import EusLispError, SList, Symbol, read_file, read_text

FAILURE_SUFFIX = "_f"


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
    types: Dict[str, str]  # type -> parent type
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

    def objects_of_type(self, type_name):
        out = []
        for name, kind in self.objects + self.domain.constants:
            while kind is not None:
                if kind == type_name:
                    out.append(name)
                    break
                kind = self.domain.types.get(kind)
        return out


# ---------------------------------------------------------------------- conversion of read forms

def _tree(form):
    if isinstance(form, list):
        return tuple(_tree(item) for item in form)
    if isinstance(form, Symbol):
        return str(form)
    if isinstance(form, (int, float)):
        return str(form)
    if isinstance(form, str):
        return form.lower()
    raise PddlError(f"unexpected {type(form).__name__} in a formula")


def _typed_list(items, where):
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


def _conjunction(items):
    items = [_tree(item) for item in items]
    if not items:
        return ("and",)
    return items[0] if len(items) == 1 else ("and",) + tuple(items)


def _section(form, where):
    if not isinstance(form, list) or not form or not isinstance(form[0], Symbol):
        raise PddlError(f"{where}: expected a (:keyword ...) section, got {form!r}")
    return str(form[0])


def domain_from_forms(form, source):
    where = f"{getattr(form, 'position', source)}"
    if not (isinstance(form, list) and len(form) >= 2 and form[0] == "define" and isinstance(form[1], list)
            and len(form[1]) == 2 and form[1][0] == "domain"):
        raise PddlError(f"{where}: a domain starts with (define (domain NAME) ...)")
    domain = Domain(str(form[1][1]), {}, {}, {}, source=source)
    for section in form[2:]:
        key = _section(section, where)
        body = section[1:]
        if key == ":requirements":
            domain.requirements = [str(r) for r in body]
        elif key == ":types":
            domain.types.update({name: parent for name, parent in _typed_list(body, where)})
        elif key == ":constants":
            domain.constants = _typed_list(body, where)
        elif key == ":predicates":
            for predicate in body:
                domain.predicates[str(predicate[0])] = _typed_list(predicate[1:], where)
        elif key == ":action":
            name, options = str(body[0]), {str(k): v for k, v in zip(body[1::2], body[2::2])}
            unknown = set(options) - {":parameters", ":precondition", ":effect"}
            if unknown:
                raise PddlError(f"{section.position}: action {name}: unknown field {sorted(unknown)[0]}")
            domain.actions[name] = Action(name, _typed_list(options.get(":parameters", []), where),
                                          _tree(options.get(":precondition", SList(["and"]))),
                                          _tree(options.get(":effect", SList(["and"]))))
        else:
            raise PddlError(f"{section.position}: unknown domain section {key}")
    for type_name in list(domain.types.values()):
        if type_name != "object" and type_name not in domain.types:
            domain.types[type_name] = "object"
    domain.types.setdefault("object", None)
    return domain


def problem_from_forms(form, domain, source, failed_nodes=None):
    where = f"{getattr(form, 'position', source)}"
    if not (isinstance(form, list) and len(form) >= 2 and form[0] == "define" and isinstance(form[1], list)
            and form[1][0] == "problem"):
        raise PddlError(f"{where}: a problem starts with (define (problem NAME) ...)")
    objects, init, goal = [], frozenset(), ("and",)
    for section in form[2:]:
        key = _section(section, where)
        if key == ":domain":
            if str(section[1]) != domain.name:
                raise PddlError(f"{section.position}: problem is for domain '{section[1]}', not '{domain.name}'")
        elif key == ":objects":
            objects = _typed_list(section[1:], where)
        elif key == ":init":
            init = frozenset(_tree(atom) for atom in section[1:])
        elif key == ":goal":
            goal = _tree(section[1])
        else:
            raise PddlError(f"{section.position}: unknown problem section {key}")
    problem = Problem(str(form[1][1]), domain, objects, init, goal, source=source)
    problem.failed_nodes = list(failed_nodes) if failed_nodes is not None else default_failed_nodes(domain)
    validate(problem)
    return problem


def default_failed_nodes(domain):
    """Without JSK's *failed-nodes*: every action that has a `_f` sibling can fail."""
    return [name for name in domain.planning_actions() if domain.failure_action(name) is not None]


def _read_single(path_or_text, what):
    try:
        forms = read_file(path_or_text) if not str(path_or_text).lstrip().startswith("(") \
            else read_text(str(path_or_text), f"<{what}>")
    except EusLispError as error:
        raise PddlError(str(error)) from error
    if len(forms) != 1:
        raise PddlError(f"{path_or_text}: a {what} file holds one (define ...), found {len(forms)} forms")
    return forms[0]


def load_pddl(domain_path, problem_path, failed_nodes=None):
    """Domain and problem from PDDL text files (or the texts themselves)."""
    domain = domain_from_forms(_read_single(domain_path, "domain"), str(domain_path))
    return problem_from_forms(_read_single(problem_path, "problem"), domain, str(problem_path), failed_nodes)


# ---------------------------------------------------------------------- JSK's EusLisp form

class _EusRecord:
    """pddl-domain / pddl-action / pddl-problem instances: keyword slots, as jsk_planning keeps them."""

    def __init__(self):
        self.fields, self.actions, self.name, self.properties = {}, [], None, {}


def _register_pddl_classes(interp):
    for name in ("pddl-domain", "pddl-action", "pddl-problem"):
        interp.define_class(name, "object", factory=_EusRecord)
        cls = interp.classes[name]

        def init(obj, args):
            for key, value in zip(args[0::2], args[1::2]):
                obj.fields[str(key)] = value
            obj.name = obj.fields.get(":name")
            return obj
        cls.methods[Symbol(":init")] = init
        for key in (":name", ":requirements", ":types", ":constants", ":predicates", ":parameters",
                    ":precondition", ":effect", ":objects", ":initial-condition", ":goal-condition", ":domain"):
            def accessor(obj, args, key=key):
                if args:
                    obj.fields[key] = args[0]
                return obj.fields.get(key)
            cls.methods[Symbol(key)] = accessor

        def add(obj, args):
            if len(args) == 2 and str(args[0]) == ":action":
                obj.actions.append(args[1])
                return obj
            raise ValueError("pddl-domain :add takes :action ACTION")
        cls.methods[Symbol(":add")] = add


def _eus_list(value):
    return [] if not truthy(value) else list(value)


def _eus_parameters(value):
    """JSK writes parameters as ((?obj object) (?spot spot)) or as a PDDL typed list."""
    items = _eus_list(value)
    if items and all(isinstance(item, list) for item in items):
        return [(str(item[0]), str(item[1]) if len(item) > 1 else "object") for item in items]
    return _typed_list(items, "parameters")


def load_euslisp_task(path):
    """A JSK task file: a pddl-domain with its pddl-actions, a pddl-problem and *failed-nodes*."""
    interp = Interpreter()
    _register_pddl_classes(interp)
    try:
        interp.load_file(path)
    except EusLispError as error:
        raise PddlError(str(error)) from error
    records = [v for v in interp.globals.bindings.values() if isinstance(v, _EusRecord)]
    domains = [r for r in records if r.lisp_class.name == "pddl-domain"]
    problems = [r for r in records if r.lisp_class.name == "pddl-problem"]
    if len(domains) != 1 or len(problems) != 1:
        raise PddlError(f"{path}: needs exactly one pddl-domain and one pddl-problem in global variables, "
                        f"found {len(domains)} and {len(problems)}")
    eus_domain, eus_problem = domains[0], problems[0]
    domain = Domain(str(eus_domain.name).strip(":").lower(), {"object": None}, {}, {}, source=str(path))
    domain.requirements = [str(r) for r in _eus_list(eus_domain.fields.get(":requirements"))]
    types = [str(t) for t in _eus_list(eus_domain.fields.get(":types"))]
    domain.types.update({name: parent for name, parent in _typed_list(types, str(path))})
    domain.constants = _typed_list(_eus_list(eus_domain.fields.get(":constants")), str(path))
    for predicate in _eus_list(eus_domain.fields.get(":predicates")):
        domain.predicates[str(predicate[0])] = _typed_list(predicate[1:], str(path))
    for action in eus_domain.actions:
        name = str(action.name).lower()
        domain.actions[name] = Action(name, _eus_parameters(action.fields.get(":parameters")),
                                      _conjunction(_eus_list(action.fields.get(":precondition"))),
                                      _conjunction(_eus_list(action.fields.get(":effect"))))
    objects = [(str(o[0]), str(o[1])) if isinstance(o, list) else (str(o), "object")
               for o in _eus_list(eus_problem.fields.get(":objects"))]
    init = frozenset(_tree(atom) for atom in _eus_list(eus_problem.fields.get(":initial-condition")))
    goal_items = _eus_list(eus_problem.fields.get(":goal-condition"))
    failed = interp.globals.bindings.get("*failed-nodes*")
    failed_nodes = [str(n).lower() for n in _eus_list(failed)] if failed is not None else None
    problem = Problem(str(eus_problem.name).strip(":").lower(), domain, objects, init,
                      _conjunction(goal_items), source=str(path))
    problem.failed_nodes = failed_nodes if failed_nodes is not None else default_failed_nodes(domain)
    validate(problem)
    return problem


# ---------------------------------------------------------------------- checks

def validate(problem):
    domain = problem.domain
    names = {name for name, _ in problem.objects + domain.constants}
    for name, kind in problem.objects + domain.constants:
        if kind not in domain.types:
            raise PddlError(f"{problem.source}: object '{name}' has unknown type '{kind}'")
    for atom in problem.init:
        _check_atom(atom, domain, problem.source, "init", names)
    for name in problem.failed_nodes:
        if name not in domain.actions:
            raise PddlError(f"{problem.source}: failed node '{name}' is not an action of domain '{domain.name}'")
    for action in domain.actions.values():
        variables = {v for v, _ in action.parameters}
        _check_formula(action.precondition, domain, f"action {action.name} precondition", variables, domain.source)
        _check_formula(action.effect, domain, f"action {action.name} effect", variables, domain.source)


def _check_atom(atom, domain, source, where, names=None):
    if atom[0] not in domain.predicates:
        raise PddlError(f"{source}: {where}: unknown predicate '{atom[0]}' in {atom}")
    if len(atom) - 1 != len(domain.predicates[atom[0]]):
        raise PddlError(f"{source}: {where}: '{atom[0]}' takes {len(domain.predicates[atom[0]])} arguments, "
                        f"got {len(atom) - 1}")
    if names is not None:
        for arg in atom[1:]:
            if arg not in names:
                raise PddlError(f"{source}: {where}: unknown object '{arg}' in {atom}")


def _check_formula(formula, domain, where, variables, source):
    head = formula[0] if formula else "and"
    if head in ("and", "or"):
        for part in formula[1:]:
            _check_formula(part, domain, where, variables, source)
    elif head in ("not", "imply"):
        for part in formula[1:]:
            _check_formula(part, domain, where, variables, source)
    elif head == "when":
        _check_formula(formula[1], domain, where, variables, source)
        _check_formula(formula[2], domain, where, variables, source)
    elif head in ("forall", "exists"):
        bound = {v for v, _ in _typed_list(formula[1], where)}
        _check_formula(formula[2], domain, where, variables | bound, source)
    elif head == "=":
        if len(formula) != 3:
            raise PddlError(f"{source}: {where}: (= a b) takes two arguments")
    else:
        _check_atom(formula, domain, source, where)
        for arg in formula[1:]:
            if arg.startswith("?") and arg not in variables:
                raise PddlError(f"{source}: {where}: variable '{arg}' is not a parameter")


# ---------------------------------------------------------------------- semantics

def _substitute(formula, binding):
    if isinstance(formula, tuple):
        return tuple(_substitute(item, binding) for item in formula)
    return binding.get(formula, formula)


def holds(formula, state, problem, binding=None):
    binding = binding or {}
    head = formula[0] if formula else "and"
    if head == "and":
        return all(holds(part, state, problem, binding) for part in formula[1:])
    if head == "or":
        return any(holds(part, state, problem, binding) for part in formula[1:])
    if head == "not":
        return not holds(formula[1], state, problem, binding)
    if head == "imply":
        return not holds(formula[1], state, problem, binding) or holds(formula[2], state, problem, binding)
    if head == "=":
        return binding.get(formula[1], formula[1]) == binding.get(formula[2], formula[2])
    if head in ("forall", "exists"):
        combine = all if head == "forall" else any
        return combine(holds(formula[2], state, problem, {**binding, **extra})
                       for extra in _bindings(formula[1], problem))
    return _substitute(formula, binding) in state


def _bindings(typed_variables, problem):
    variables = _typed_list(typed_variables, "quantifier")
    choices = [problem.objects_of_type(kind) for _, kind in variables]
    for values in product(*choices):
        yield {var: value for (var, _), value in zip(variables, values)}


def _effects(formula, state, problem, binding, adds, deletes):
    head = formula[0] if formula else "and"
    if head == "and":
        for part in formula[1:]:
            _effects(part, state, problem, binding, adds, deletes)
    elif head == "not":
        deletes.add(_substitute(formula[1], binding))
    elif head == "forall":
        for extra in _bindings(formula[1], problem):
            _effects(formula[2], state, problem, {**binding, **extra}, adds, deletes)
    elif head == "when":
        if holds(formula[1], state, problem, binding):
            _effects(formula[2], state, problem, binding, adds, deletes)
    else:
        adds.add(_substitute(formula, binding))


def ground_binding(action, args):
    if len(args) != len(action.parameters):
        raise PddlError(f"action {action.name} takes {len(action.parameters)} arguments, got {len(args)}")
    return {var: value for (var, _), value in zip(action.parameters, args)}


def applicable(problem, state, action_name, args):
    action = problem.domain.actions[action_name]
    return holds(action.precondition, state, problem, ground_binding(action, args))


def apply_action(problem, state, action_name, args):
    """The state after the action's effects (deletes first, then adds, as PDDL does)."""
    action = problem.domain.actions[action_name]
    adds, deletes = set(), set()
    _effects(action.effect, state, problem, ground_binding(action, args), adds, deletes)
    return frozenset((set(state) - deletes) | adds)


# ---------------------------------------------------------------------- PDDL text out

def _text(formula):
    if isinstance(formula, tuple):
        return "(" + " ".join(_text(item) for item in formula) + ")"
    return formula


def _typed_text(items):
    return " ".join(f"{name} - {kind}" for name, kind in items)


def domain_text(domain, actions=None):
    actions = domain.planning_actions() if actions is None else actions
    requirements = sorted(set(domain.requirements) | {":strips", ":typing", ":negative-preconditions",
                                                      ":equality", ":conditional-effects", ":disjunctive-preconditions",
                                                      ":universal-preconditions"})
    types = " ".join(f"{name} - {parent}" for name, parent in domain.types.items() if parent is not None)
    lines = [f"(define (domain {domain.name})", f"  (:requirements {' '.join(requirements)})",
             f"  (:types {types})"]
    if domain.constants:
        lines.append(f"  (:constants {_typed_text(domain.constants)})")
    lines.append("  (:predicates " + " ".join(f"({name} {_typed_text(args)})" for name, args in domain.predicates.items()) + ")")
    for action in actions.values():
        lines.append(f"  (:action {action.name} :parameters ({_typed_text(action.parameters)})\n"
                     f"    :precondition {_text(action.precondition)}\n    :effect {_text(action.effect)})")
    return "\n".join(lines) + ")\n"


def problem_text(problem, init=None):
    init = problem.init if init is None else init
    return (f"(define (problem {problem.name}) (:domain {problem.domain.name})\n"
            f"  (:objects {_typed_text(problem.objects)})\n"
            f"  (:init {' '.join(_text(atom) for atom in sorted(init))})\n"
            f"  (:goal {_text(problem.goal)}))\n")
