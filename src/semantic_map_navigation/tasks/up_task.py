"""The task in unified-planning: its problem built through UP's API (no PDDL text is written back
for UP to read), and UP's sequential simulator as the one semantics of states and actions.

A state is a frozenset of the ground atoms that hold, e.g. {('at', 'start'), ('closed',)}: that is
what the transition graph keeps and saves; here it is turned into UP's state and back.
"""
import warnings
from collections import OrderedDict
from itertools import product

from .pddl_model import PddlError


def environment():
    from unified_planning.shortcuts import get_environment
    env = get_environment()
    env.credits_stream = None  # the engines' banners would end up in every log
    env.error_used_name = False  # PDDL keeps actions and predicates apart: JSK's (open ?obj) and action open
    warnings.filterwarnings("ignore", message=r"Name .* already defined", category=UserWarning,
                            module=r"unified_planning\.")
    return env


class UpTask:
    def __init__(self, problem):
        import unified_planning.shortcuts as up
        self.up, self.problem, self.env = up, problem, environment()
        domain = problem.domain
        self.types = {}
        for name in _parents_first(domain.types):
            parent = domain.types[name]
            self.types[name] = up.UserType(name, self.types[parent] if parent is not None else None)
        self.objects = {name: up.Object(name, self._type(kind, f"object {name}")) for name, kind in problem.all_objects()}
        self.fluents = {name: up.Fluent(name, up.BoolType(), OrderedDict(
            (_identifier(var, i), self._type(kind, f"predicate {name}")) for i, (var, kind) in enumerate(args)))
            for name, args in domain.predicates.items()}
        self.actions = {name: self._action(action) for name, action in domain.actions.items()}
        self.ground_atoms = [(name,) + combination for name, args in domain.predicates.items()
                             for combination in product(*(self.objects_of_type(kind) for _, kind in args))]
        self.base = self.up_problem(problem.init, planning_only=False)
        self.simulator = up.SequentialSimulator(self.base)

    # ------------------------------------------------------------------ building
    def _type(self, kind, where):
        if kind not in self.types:
            raise PddlError(f"{self.problem.source}: {where}: unknown type '{kind}'")
        return self.types[kind]

    def objects_of_type(self, kind):
        def derives(name):
            while name is not None:
                if name == kind:
                    return True
                name = self.problem.domain.types.get(name)
            return False
        return tuple(name for name, object_kind in self.problem.all_objects() if derives(object_kind))

    def _action(self, action):
        up = self.up
        parameters = OrderedDict((_identifier(var, i), self._type(kind, f"action {action.name}"))
                                 for i, (var, kind) in enumerate(action.parameters))
        up_action = up.InstantaneousAction(action.name, parameters)
        scope = {var: up_action.parameter(name) for (var, _), name in zip(action.parameters, parameters)}
        where = f"action {action.name}"
        precondition = self.expression(action.precondition, scope, where)
        if not precondition.is_true():
            up_action.add_precondition(precondition)
        for fluent, value, condition, bound in self._effects(action.effect, scope, where, up.TRUE(), ()):
            up_action.add_effect(fluent, value, condition, forall=bound)
        return up_action

    def expression(self, formula, scope, where):
        """A formula of the model as a UP expression; `scope` maps ?variables to UP parameters/variables."""
        up = self.up
        head = formula[0] if formula else "and"
        parts = formula[1:]
        if head == "and":
            return up.And(*(self.expression(p, scope, where) for p in parts)) if parts else up.TRUE()
        if head == "or":
            return up.Or(*(self.expression(p, scope, where) for p in parts))
        if head == "not":
            return up.Not(self.expression(parts[0], scope, where))
        if head == "imply":
            return up.Implies(self.expression(parts[0], scope, where), self.expression(parts[1], scope, where))
        if head == "=":
            left, right = (self._term(t, scope, where) for t in parts)
            if not (left.type.is_compatible(right.type) or right.type.is_compatible(left.type)):
                return up.FALSE()  # objects of unrelated types are never equal
            return up.Equals(left, right)
        if head in ("forall", "exists"):
            variables, inner = self._variables(parts[0], scope, where)
            body = self.expression(parts[1], inner, where)
            return (up.Forall if head == "forall" else up.Exists)(body, *variables)
        if head == "when":
            raise PddlError(f"{self.problem.source}: {where}: 'when' belongs in an effect")
        return self.fluents[head](*(self._term(t, scope, where) for t in parts))

    def _effects(self, formula, scope, where, condition, bound):
        up = self.up
        head = formula[0] if formula else "and"
        if head == "and":
            for part in formula[1:]:
                yield from self._effects(part, scope, where, condition, bound)
        elif head == "not":
            yield self.expression(formula[1], scope, where), up.FALSE(), condition, bound
        elif head == "forall":
            variables, inner = self._variables(formula[1], scope, where)
            yield from self._effects(formula[2], inner, where, condition, bound + tuple(variables))
        elif head == "when":
            guard = self.expression(formula[1], scope, where)
            yield from self._effects(formula[2], scope, where,
                                     guard if condition.is_true() else up.And(condition, guard), bound)
        elif head in ("or", "exists", "imply", "="):
            raise PddlError(f"{self.problem.source}: {where}: '{head}' cannot be an effect")
        else:
            yield self.expression(formula, scope, where), up.TRUE(), condition, bound

    def _variables(self, typed, scope, where):
        from .pddl_model import typed_list
        variables, inner = [], dict(scope)
        for i, (var, kind) in enumerate(typed_list(typed, where)):
            variable = self.up.Variable(f"{_identifier(var, i)}_{len(scope) + len(variables)}", self._type(kind, where))
            variables.append(variable)
            inner[var] = self.env.expression_manager.VariableExp(variable)
        return variables, inner

    def _term(self, term, scope, where):
        if term.startswith("?"):
            if term not in scope:
                raise PddlError(f"{self.problem.source}: {where}: variable '{term}' is not a parameter")
            return scope[term]
        if term not in self.objects:
            raise PddlError(f"{self.problem.source}: {where}: unknown object '{term}'")
        return self.env.expression_manager.ObjectExp(self.objects[term])

    def up_problem(self, state, planning_only=True):
        """A UP problem from `state` to the goal; the planner's has no failure actions (they are outcomes)."""
        up = self.up
        problem = up.Problem(self.problem.name, initial_defaults={up.BoolType(): up.FALSE()})
        for fluent in self.fluents.values():
            problem.add_fluent(fluent, default_initial_value=False)
        problem.add_objects(list(self.objects.values()))
        names = self.problem.domain.planning_actions() if planning_only else self.problem.domain.actions
        for name in names:
            problem.add_action(self.actions[name])
        for atom in state:
            problem.set_initial_value(self._atom(atom), True)
        problem.add_goal(self.expression(self.problem.goal, {}, "goal"))
        return problem

    # ------------------------------------------------------------------ states
    def _atom(self, atom):
        if atom[0] not in self.fluents:
            raise PddlError(f"{self.problem.source}: unknown predicate '{atom[0]}' in {atom}")
        return self.fluents[atom[0]](*(self.objects[name] for name in atom[1:]))

    def up_state(self, state):
        from unified_planning.model import UPState
        return UPState({self._atom(atom): self.up.TRUE() for atom in state}, self.base)

    def atoms(self, up_state):
        return frozenset(atom for atom in self.ground_atoms if up_state.get_value(self._atom(atom)).is_true())

    def _call(self, name, args):
        if name not in self.actions:
            raise PddlError(f"{self.problem.source}: no action '{name}'")
        return self.actions[name], tuple(self.objects[a] for a in args)

    def goal_holds(self, state):
        return self.simulator.is_goal(self.up_state(state))

    def applicable(self, state, name, args):
        from unified_planning.exceptions import UPInvalidActionError
        try:
            return self.simulator.is_applicable(self.up_state(state), *self._call(name, args))
        except UPInvalidActionError:  # the grounding's precondition is false whatever the state
            return False

    def apply(self, state, name, args):
        """The state after the action, or None where its precondition does not hold."""
        from unified_planning.exceptions import UPInvalidActionError
        try:
            after = self.simulator.apply(self.up_state(state), *self._call(name, args))
        except UPInvalidActionError:  # e.g. (move-to_f start somewhere) with (not (= ?to somewhere))
            return None
        return None if after is None else self.atoms(after)


def _parents_first(types):
    ordered, seen = [], set()

    def visit(name, chain=()):
        if name in seen:
            return
        if name in chain:
            raise PddlError(f"type '{name}' is its own ancestor")
        parent = types.get(name)
        if parent is not None:
            visit(parent, chain + (name,))
        seen.add(name)
        ordered.append(name)
    for name in types:
        visit(name)
    return ordered


def _identifier(variable, index):
    """A parameter name UP and PDDL writers take: ?from -> p_from (some PDDL names are Python keywords)."""
    return "p_" + variable.lstrip("?").replace("-", "_") if variable.lstrip("?") else f"p{index}"
