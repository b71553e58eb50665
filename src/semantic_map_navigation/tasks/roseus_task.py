"""JSK's roseus task scripts (jsk_planning's pddl_planner demos, solve-*.l) read as they are.

Such a script builds a pddl-domain, its pddl-actions and a pddl-problem, names the actions that can
fail in *failed-nodes*, then asks pddl_planner for a plan and a graph and shows or runs them.  The
script is evaluated: its domain, problem and failure forms count, and what belongs to roseus at
run time is skipped with one line each:
- the `#!` line, `ros::` and `unix::` calls (a parameter read gives its default, or nil), ros::exit
  (ends the script there);
- `require` / `load` of pddl_planner's, roseus_smach's and roseus's own files (this module provides
  the pddl classes; the package plans and builds the graph itself); any other `package://` path is
  found through rospack, and a file that is needed and missing is an error naming it;
- the planning and graph calls (pddl-plan-to-graph, solve-pddl-planning, ...): each is recorded with
  the domain and problem as they stand at that call, and returns a stand-in whose messages (a graph's
  :write-to-pdf) are skipped; printing, viewing and state-machine calls are skipped unevaluated.
The task is the first planning call's domain and problem, or the script's only domain and problem
when it makes no call (a call inside `(when (ros::get-param ...))` is not made).
"""
import copy
import logging
import os
import re
from dataclasses import dataclass
from typing import List, Optional

from ..euslisp_compat.interpreter import Interpreter, LispClass, split_keywords, truthy
from ..euslisp_compat.sexpr import NIL, T, EusLispError, Symbol, read_text, symbol
from .pddl_model import (Action, Domain, PddlError, Problem, complete_types, default_failed_nodes,
                         promote_undeclared_constants, typed_list, validate)
from .pddl_reader import conjunction, init_atoms, tree

LOG = logging.getLogger(__name__)

RUNTIME_PACKAGES = ("pddl_planner", "roseus_smach", "roseus")  # their files: provided or not needed here
RUNTIME_NAMESPACES = ("ros", "unix")  # ros::get-param, unix::sleep
UNEVALUATED_CALLS = ("piped-fork", "exec-smach-with-spin", "pddl-graph-to-smach", "make-readable-graph",
                     "smach-exec", "pddl-result-to-smach")
PRINT_CALLS = ("pprint", "print", "warn", "warning-message", "terpri")
PLANNING_CALLS = ("pddl-plan-to-graph", "solve-pddl-planning", "make-graph-from-pddl-results", "add-failed-nodes")


@dataclass
class PlanningCall:
    """One of the script's calls to pddl_planner, with the task as it stood then."""
    function: str
    domain: Optional[object]
    problem: Optional[object]
    failed_nodes: Optional[list]  # as given to the call, or None


class _Record:
    """A pddl-domain, pddl-action or pddl-problem instance: its keyword slots."""

    def __init__(self):
        self.fields, self.actions = {}, []

    @property
    def name(self):
        return self.fields.get(":name")

    def snapshot(self):
        out = _Record()
        out.lisp_class = self.lisp_class
        out.fields, out.actions = dict(self.fields), list(self.actions)
        return out


class _StandIn:
    """What a skipped planning or graph call returns: every message to it is skipped."""

    def __init__(self, what="planning result"):
        self.what = what


class _StandInClass(LispClass):
    def __init__(self, reader):
        super().__init__("pddl-planner-result", None, (), factory=_StandIn)
        self.reader = reader

    def find_method(self, selector):
        def skipped(obj, args):
            self.reader.skip(f"(send <{obj.what}> {selector} ...)", "pddl_planner's graph at run time")
            return NIL
        return self, skipped


class _ScriptEnd(Exception):
    """ros::exit: the script stops there."""


def _record_methods(reader, cls):
    def init(obj, args):
        for key, value in zip(args[0::2], args[1::2]):
            obj.fields[str(key)] = value
        return obj
    cls.methods[Symbol(":init")] = init
    for key in (":name", ":requirements", ":types", ":constants", ":predicates", ":parameters",
                ":precondition", ":effect", ":objects", ":initial-condition", ":goal-condition", ":domain"):
        def accessor(obj, args, key=key):
            if args:
                obj.fields[key] = args[0]
            return obj.fields.get(key, NIL)
        cls.methods[Symbol(key)] = accessor

    def add(obj, args):
        if len(args) != 2:
            raise ValueError(":add takes :action ACTION, :initial-condition ATOM or :goal-condition ATOM")
        what = str(args[0])
        if what == ":action":
            obj.actions.append(args[1])
        elif what in (":initial-condition", ":goal-condition", ":objects"):
            old = obj.fields.get(what)
            obj.fields[what] = (list(old) if truthy(old) else []) + [args[1]]
        else:
            raise ValueError(f":add {what} is not one of :action, :initial-condition, :goal-condition, :objects")
        return obj
    cls.methods[Symbol(":add")] = add


class RoseusTaskReader(Interpreter):
    def __init__(self, report=None, search_path=()):
        super().__init__(search_path)
        self.report = report or LOG.info
        self.calls: List[PlanningCall] = []
        self.reported = set()
        for name in ("pddl-domain", "pddl-action", "pddl-problem"):
            _record_methods(self, self.define_class(name, "object", factory=_Record))
        self.stand_in_class = _StandInClass(self)
        self.functions.update({symbol(name): function for name, function in self._functions().items()})
        for name in ("load", "require"):
            self.special_forms[symbol(name)] = self._file_form(self.special_forms[symbol(name)])

    # ------------------------------------------------------------------ what is skipped
    def skip(self, what, why):
        if (what, why) not in self.reported:
            self.reported.add((what, why))
            self.report(f"{self.current_file or 'task script'}: skipped {what}: {why}")

    def read_forms(self, path):
        try:
            with open(path, encoding="utf-8") as stream:
                text = stream.read()
        except OSError as error:
            raise EusLispError(f"{path}: cannot read: {error.strerror}") from error
        if text.startswith("#!"):
            first, _, rest = text.partition("\n")
            self.skip(f"the '{first.strip()}' line", "it names roseus as the interpreter")
            text = "\n" + rest  # the lines keep their numbers
        return read_text(text, path, on_unclosed=lambda where: self.report(
            f"{where}: the list opened here is never closed; EusLisp closes it at the end of the file, and so "
            "does this reader"))

    def eval(self, form, env):
        head = form[0] if isinstance(form, list) and form and isinstance(form[0], Symbol) else None
        if head is not None and head not in self.special_forms:
            if head.package in RUNTIME_NAMESPACES:
                return self._runtime_call(form, env)
            if head in UNEVALUATED_CALLS:
                self.skip(f"({head} ...)", "it shows or runs the graph at run time")
                return NIL
        return super().eval(form, env)

    def _runtime_call(self, form, env):
        name = f"{form[0].package}::{form[0]}"
        if form[0] == "exit":
            self.skip(f"({name})", "the rest of the script is not evaluated")
            raise _ScriptEnd()
        if form[0] == "get-param":
            default = self.eval(form[2], env) if len(form) > 2 else NIL
            self.skip(f"({name} {form[1] if len(form) > 1 else ''})", f"no ROS parameter is read; "
                      f"{'its default' if len(form) > 2 else 'nil'} is used")
            return default
        self.skip(f"({name} ...)", "a roseus call at run time; nil is used")
        return NIL

    def _file_form(self, original):
        def handler(interp, form, env):
            name = str(self.eval(form[2] if form[0] == "require" and len(form) > 2 else form[1], env))
            match = re.match(r"package://([^/]+)/(.*)", name)
            if match and match.group(1) in RUNTIME_PACKAGES:
                self.skip(f"({form[0]} \"{name}\")", f"{match.group(1)}'s own file (this package plans and "
                          "builds the graph itself)")
                return T
            if match:
                path = os.path.join(self._package_path(match.group(1), name, form), match.group(2))
                if not os.path.isfile(path):
                    raise EusLispError(f"{form.position}: cannot find file '{name}' ({path} does not exist)")
                resolved = type(form)([form[0], path] if form[0] == "load" else [form[0], form[1], path])
                resolved.position = form.position
                form = resolved
            return original(interp, form, env)
        return handler

    @staticmethod
    def _package_path(package, name, form):
        try:
            import rospkg
            return rospkg.RosPack().get_path(package)
        except ImportError:
            raise EusLispError(f"{form.position}: cannot find file '{name}': rospkg is not installed") from None
        except Exception as error:  # rospkg.ResourceNotFound, and its cousins for a broken ROS_PACKAGE_PATH
            raise EusLispError(f"{form.position}: cannot find file '{name}': ROS package '{package}' "
                               f"not found ({type(error).__name__})") from None

    # ------------------------------------------------------------------ functions scripts use
    def _functions(self):
        def planning(function):
            def call(args):
                positional, keywords = split_keywords(args, function)
                keywords = {str(k): v for k, v in keywords.items()}
                domain, problem, failed = keywords.get(":domain"), keywords.get(":problem"), keywords.get(":failed-nodes")
                if function == "solve-pddl-planning" and len(positional) >= 2:
                    domain, problem = positional[0], positional[1]
                if function == "add-failed-nodes" and len(positional) >= 2:
                    failed = positional[1]
                self.calls.append(PlanningCall(
                    function, domain.snapshot() if isinstance(domain, _Record) else None,
                    problem.snapshot() if isinstance(problem, _Record) else None,
                    None if failed is None else (list(failed) if truthy(failed) else [])))
                self.skip(f"({function} ...)", "recorded: the package plans and builds the graph itself")
                obj = self.instantiate(self.stand_in_class)
                obj.what = function
                if function in ("pddl-plan-to-graph", "solve-pddl-planning"):
                    self.globals.bindings[symbol("*result*")] = obj  # pddl_planner leaves its result there
                return obj
            return call

        def printing(name):
            def call(args):
                self.skip(f"({name} ...)", "printing")
                return args[0] if args else NIL
            return call

        def format_(args):
            if len(args) < 2:
                raise ValueError("format takes a destination and a control string")
            pieces = iter(args[2:])
            text = re.sub(r"~[aAsSdD%]", lambda m: "\n" if m.group(0) == "~%" else str(next(pieces, "")), str(args[1]))
            if truthy(args[0]):
                self.skip("(format t ...)", "printing")
                return NIL
            return text

        def subseq(args):
            sequence, start = args[0], int(args[1])
            end = int(args[2]) if len(args) > 2 and truthy(args[2]) else len(sequence)
            if not 0 <= start <= end <= len(sequence):
                raise ValueError(f"subseq {start} {end} of a sequence of length {len(sequence)}")
            return sequence[start:end]

        def copy_object(args):
            value = args[0]
            return value.snapshot() if isinstance(value, _Record) else copy.deepcopy(value)

        functions = {name: planning(name) for name in PLANNING_CALLS}
        functions.update({name: printing(name) for name in PRINT_CALLS})
        functions.update({
            "format": format_, "subseq": subseq, "copy-object": copy_object,
            "string=": lambda a: T if str(a[0]) == str(a[1]) else NIL,
            "string-upcase": lambda a: str(a[0]).upper(), "string-downcase": lambda a: str(a[0]).lower(),
            "string": lambda a: str(a[0]),
            "last": lambda a: list(a[0])[-1:] if truthy(a[0]) else NIL,
            "find-package": lambda a: NIL, "make-package": lambda a: T,
        })
        return functions

    def load_script(self, path):
        self.globals.bindings[symbol("*eustop-argument*")] = ["roseus", os.path.abspath(path)]
        try:
            self.load_file(path)
        except _ScriptEnd:
            pass


# ---------------------------------------------------------------------- records -> the task model

def _items(value):
    return [] if not truthy(value) else list(value)


def _parameters(value, where):
    """JSK writes ((?obj object) (?from ?to spot)): a group of variables and their type; or a PDDL typed list."""
    items = _items(value)
    if items and all(isinstance(item, list) for item in items):
        out = []
        for item in items:
            names = [str(x) for x in item[:-1]] if len(item) > 1 else [str(item[0])]
            out += [(name, str(item[-1]) if len(item) > 1 else "object") for name in names]
        return out
    return typed_list(items, where)


def _objects(value, where):
    """((START . spot) ...) pairs, bare names (of type object), or a PDDL typed list."""
    items = _items(value)
    if all(isinstance(item, list) for item in items):
        return [(str(item[0]), str(item[1]) if len(item) > 1 else "object") for item in items]
    return typed_list(items, where)


def _failed_node_names(entries, report, where):
    """Action names; JSK's planner ignores what is not one (a demo passes `(list 'detect :debug nil)`)."""
    names = []
    for entry in entries:
        if isinstance(entry, Symbol) and (entry.is_keyword or entry == NIL):
            report(f"{where}: skipped failed-node entry '{entry}': not an action name")
            continue
        names.append(str(entry).lower())
    return names


def _domain(record, source):
    domain = Domain(str(record.name).strip(":").lower(), {"object": None}, {}, {}, source=source)
    domain.requirements = [str(r) for r in _items(record.fields.get(":requirements"))]
    domain.types.update({name: parent for name, parent in typed_list(_items(record.fields.get(":types")), source)})
    domain.constants = typed_list(_items(record.fields.get(":constants")), source)
    for predicate in _items(record.fields.get(":predicates")):
        domain.predicates[str(predicate[0])] = typed_list(predicate[1:], source)
    for action in record.actions:
        if not isinstance(action, _Record):
            raise PddlError(f"{source}: the domain's :add :action got something that is not a pddl-action")
        name = str(action.name).lower()
        domain.actions[name] = Action(name, _parameters(action.fields.get(":parameters"), f"{source}: action {name}"),
                                      conjunction(_items(action.fields.get(":precondition"))),
                                      conjunction(_items(action.fields.get(":effect"))))
    complete_types(domain)
    return domain


def _chosen_records(reader, path):
    """The (domain, problem, failed-node entries or None) the task is made of."""
    made = [call for call in reader.calls if call.domain is not None and call.problem is not None]
    given = [call.failed_nodes for call in reader.calls if call.failed_nodes is not None]
    if made:
        if len(made) > 1:
            reader.report(f"{path}: the script plans {len(made)} problems; the task is the first, "
                          f"'{made[0].problem.name}' ({made[0].function})")
        failed = made[0].failed_nodes if made[0].failed_nodes is not None else \
            ([entry for entries in given for entry in entries] if given else None)
        return made[0].domain, made[0].problem, failed
    records = [value for value in reader.globals.bindings.values() if isinstance(value, _Record)]
    domains = [r for r in records if r.lisp_class.name == "pddl-domain"]
    problems = [r for r in records if r.lisp_class.name == "pddl-problem"]
    if len(domains) != 1 or len(problems) != 1:
        raise PddlError(f"{path}: makes no planning call and needs exactly one pddl-domain and one pddl-problem "
                        f"in global variables, found {len(domains)} and {len(problems)}")
    return domains[0], problems[0], ([entry for entries in given for entry in entries] if given else None)


def load_roseus_task(path, report=None):
    """The task of a JSK roseus script (or of a bare file of pddl-domain / pddl-problem forms)."""
    report = report or LOG.info
    path = str(path)
    reader = RoseusTaskReader(report)
    try:
        reader.load_script(path)
    except EusLispError as error:
        raise PddlError(str(error)) from error
    domain_record, problem_record, failed = _chosen_records(reader, path)
    if failed is None:
        variable = reader.globals.bindings.get(symbol("*failed-nodes*"))
        failed = _items(variable) if variable is not None else None
    domain = _domain(domain_record, path)
    problem = Problem(str(problem_record.name).strip(":").lower(), domain,
                      _objects(problem_record.fields.get(":objects"), path),
                      init_atoms(_items(problem_record.fields.get(":initial-condition")), path),
                      conjunction(_items(problem_record.fields.get(":goal-condition"))), source=path)
    problem.failed_nodes = _failed_node_names(failed, report, path) if failed is not None \
        else default_failed_nodes(domain)
    moved = promote_undeclared_constants(problem)
    if moved:
        report(f"{path}: objects the domain names but only the problem declares are the domain's constants: "
               f"{', '.join(moved)}")
    validate(problem)
    return problem
