"""PDDL text (a domain file and a problem file) read into the package's task model."""
from ..euslisp_compat.sexpr import EusLispError, SList, Symbol, read_file, read_text
from .pddl_model import (Action, Domain, PddlError, Problem, complete_types, default_failed_nodes,
                         promote_undeclared_constants, typed_list, validate)


def tree(form):
    """A read form as the model's formula: nested tuples of lower-case strings."""
    if isinstance(form, list):
        return tuple(tree(item) for item in form)
    if isinstance(form, (Symbol, int, float)):
        return str(form)
    if isinstance(form, str):
        return form.lower()
    raise PddlError(f"unexpected {type(form).__name__} in a formula")


def conjunction(items):
    """JSK writes preconditions and effects as a list of conditions: their conjunction."""
    items = [tree(item) for item in items]
    if not items:
        return ("and",)
    return items[0] if len(items) == 1 else ("and",) + tuple(items)


def init_atoms(items, where):
    """The true atoms of an initial condition; `(not ...)` literals (JSK writes some) are what the
    closed world says anyway, so they are dropped."""
    atoms = set()
    for item in items:
        atom = tree(item)
        if not atom or not isinstance(atom, tuple):
            raise PddlError(f"{where}: initial condition {atom!r} is not an atom")
        if atom[0] != "not":
            atoms.add(atom)
    return frozenset(atoms)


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
            domain.types.update({name: parent for name, parent in typed_list(body, where)})
        elif key == ":constants":
            domain.constants = typed_list(body, where)
        elif key == ":predicates":
            for predicate in body:
                domain.predicates[str(predicate[0])] = typed_list(predicate[1:], where)
        elif key == ":action":
            name, options = str(body[0]), {str(k): v for k, v in zip(body[1::2], body[2::2])}
            unknown = set(options) - {":parameters", ":precondition", ":effect"}
            if unknown:
                raise PddlError(f"{section.position}: action {name}: unknown field {sorted(unknown)[0]}")
            domain.actions[name] = Action(name, typed_list(options.get(":parameters", []), where),
                                          tree(options.get(":precondition", SList(["and"]))),
                                          tree(options.get(":effect", SList(["and"]))))
        else:
            raise PddlError(f"{section.position}: unknown domain section {key}")
    complete_types(domain)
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
            objects = typed_list(section[1:], where)
        elif key == ":init":
            init = init_atoms(section[1:], where)
        elif key == ":goal":
            goal = tree(section[1])
        else:
            raise PddlError(f"{section.position}: unknown problem section {key}")
    problem = Problem(str(form[1][1]), domain, objects, init, goal, source=source)
    problem.failed_nodes = list(failed_nodes) if failed_nodes is not None else default_failed_nodes(domain)
    promote_undeclared_constants(problem)
    validate(problem)
    return problem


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
