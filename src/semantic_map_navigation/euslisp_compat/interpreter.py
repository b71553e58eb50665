"""An evaluator for the subset of EusLisp that scene, object and task files use.

It is not a EusLisp: it knows the special forms, functions and classes those files need (listed in
euslisp_compat/README.md) and stops with FILE:LINE:COLUMN on anything else, rather than guessing.
"""
import math
import os

import numpy as np

from . import coords as geo
from .colours import DEFAULT_COLOUR, named_colour
from .sexpr import NIL, T, EusLispError, SList, Symbol, read_file, symbol


class LispClass:
    def __init__(self, name, superclass=None, slots=(), factory=None):
        self.name, self.superclass, self.slots = name, superclass, list(slots)
        self.methods = {}  # keyword -> Closure (user) or callable(interp, obj, args) (built-in)
        self.factory = factory  # built-in classes: () -> a fresh Python object

    def find_method(self, selector):
        cls = self
        while cls is not None:
            if selector in cls.methods:
                return cls, cls.methods[selector]
            cls = cls.superclass
        return None, None

    def root_factory(self):
        cls = self
        while cls.factory is None:
            cls = cls.superclass
        return cls.factory

    def derives_from(self, name):
        cls = self
        while cls is not None:
            if cls.name == name:
                return True
            cls = cls.superclass
        return False

    def all_slots(self):
        out, cls = [], self
        while cls is not None:
            out = cls.slots + out
            cls = cls.superclass
        return out


class Env:
    def __init__(self, bindings=None, parent=None):
        self.bindings = dict(bindings or {})
        self.parent = parent

    def find(self, name):
        env = self
        while env is not None:
            if name in env.bindings:
                return env
            env = env.parent
        return None


class SlotEnv(Env):
    """Method bodies see the instance's slots as variables."""

    def __init__(self, instance, parent):
        super().__init__(instance.slots, parent)
        self.bindings = instance.slots  # shared, so setq writes the slot


class Closure:
    def __init__(self, name, lambda_list, body, env, position):
        self.name, self.body, self.env, self.position = name, body, env, position
        self.spec = _parse_lambda_list(lambda_list, position)


def _parse_lambda_list(items, position):
    spec = {"required": [], "optional": [], "rest": None, "key": [], "allow": False, "aux": []}
    mode = "required"
    for item in items:
        if isinstance(item, Symbol) and item.startswith("&"):
            if item == "&allow-other-keys":
                spec["allow"] = True
                continue
            mode = {"&optional": "optional", "&rest": "rest", "&key": "key", "&aux": "aux"}.get(item)
            if mode is None:
                raise EusLispError(f"{position}: lambda-list keyword '{item}' is outside the subset")
            continue
        name, default = (item[0], item[1] if len(item) > 1 else NIL) if isinstance(item, list) else (item, NIL)
        if mode == "rest":
            spec["rest"] = name
        elif mode == "key":
            if isinstance(name, list):  # ((:name var) default)
                keyword, name = name[0], name[1]
            else:
                keyword = symbol(":" + name)
            spec["key"].append((keyword, name, default))
        else:
            spec[mode].append(name if mode == "required" else (name, default))
    return spec


def truthy(value):
    return not (value is None or (isinstance(value, Symbol) and value == NIL) or
                (isinstance(value, list) and len(value) == 0))


def split_keywords(args, where, allowed=None):
    """Positional arguments and a {keyword: value} dict from an argument list."""
    positional, keywords, i = [], {}, 0
    while i < len(args):
        arg = args[i]
        if isinstance(arg, Symbol) and arg.is_keyword and i + 1 < len(args):
            if allowed is not None and arg not in allowed:
                raise ValueError(f"{where}: unknown keyword {arg} (known: {' '.join(sorted(allowed))})")
            keywords[arg] = args[i + 1]
            i += 2
        else:
            positional.append(arg)
            i += 1
    return positional, keywords


class Interpreter:
    def __init__(self, search_path=()):
        self.search_path = [str(p) for p in search_path]
        self.globals = Env()
        self.classes = {}
        self.loaded = set()
        self.provided = set()
        self.current_file = None
        self.special_forms = _special_forms()
        self.warnings = []
        self.calling = None  # the form of the message being sent (where a built-in method was called)
        self.functions = _builtin_functions(self)
        for name, value in {"t": T, "nil": NIL, "pi": math.pi, "pi/2": math.pi / 2, "2pi": 2 * math.pi}.items():
            self.globals.bindings[name] = value
        _define_geometry_classes(self)

    # ------------------------------------------------------------------ classes
    def define_class(self, name, superclass=None, slots=(), factory=None):
        cls = LispClass(name, self.classes[superclass] if superclass else None, slots, factory)
        self.classes[name] = cls
        self.globals.bindings[name] = cls
        return cls

    def instantiate(self, cls):
        obj = cls.root_factory()()
        obj.lisp_class = cls
        if not hasattr(obj, "slots"):
            obj.slots = {}
        for slot in cls.all_slots():
            obj.slots.setdefault(slot, NIL)
        return obj

    def class_of(self, obj):
        cls = getattr(obj, "lisp_class", None)
        if cls is None:
            name = getattr(obj, "lisp_class_name", None)
            cls = self.classes.get(name)
        return cls

    # ------------------------------------------------------------------ files
    def resolve(self, name, position):
        candidates = [name] if os.path.isabs(name) else []
        if not os.path.isabs(name):
            bases = ([os.path.dirname(self.current_file)] if self.current_file else []) + self.search_path
            candidates += [os.path.join(base, name) for base in dict.fromkeys(bases)]
        for candidate in candidates:
            for path in (candidate, candidate + ".l"):
                if os.path.isfile(path):
                    return os.path.abspath(path)
        searched = ", ".join(dict.fromkeys(os.path.dirname(c) or "." for c in candidates)) or "nowhere"
        raise EusLispError(f"{position}: cannot find file '{name}' (searched {searched}; "
                           "add its directory with --objects-path)")

    def load_file(self, path):
        path = os.path.abspath(path)
        self.loaded.add(path)
        previous, self.current_file = self.current_file, path
        try:
            result = NIL
            for form in self.read_forms(path):
                result = self.eval(form, self.globals)
            return result
        finally:
            self.current_file = previous

    def read_forms(self, path):
        """The top-level forms of the file at `path` (a reader for another dialect overrides this)."""
        return read_file(path)

    # ------------------------------------------------------------------ evaluation
    def eval(self, form, env):
        if isinstance(form, Symbol):
            if form.is_keyword:
                return form
            found = env.find(form)
            if found is None:
                found = self.globals.find(form)
            if found is None:
                raise EusLispError(f"{form.position}: unbound variable '{form}'")
            return found.bindings[form]
        if not isinstance(form, SList):
            return form
        if not form:
            return NIL
        head = form[0]
        try:
            if isinstance(head, Symbol) and head in self.special_forms:
                return self.special_forms[head](self, form, env)
            function = self.function_value(head, env, form)
            args = [self.eval(arg, env) for arg in form[1:]]
            return self.apply(function, args, form)
        except EusLispError:
            raise
        except (ValueError, TypeError, IndexError, KeyError, ZeroDivisionError, np.linalg.LinAlgError) as error:
            raise EusLispError(f"{form.position}: in ({head} ...): {error}") from error

    def function_value(self, head, env, form):
        if isinstance(head, SList) and head and head[0] == "lambda":
            return self.eval(head, env)
        if not isinstance(head, Symbol):
            raise EusLispError(f"{form.position}: cannot call {head!r}")
        if head in self.functions:
            return self.functions[head]
        raise EusLispError(f"{form.position}: unknown function '{head}' (outside the subset this reader evaluates)")

    def apply(self, function, args, form):
        if isinstance(function, Closure):
            return self.call_closure(function, args, form)
        if callable(function):
            return function(args)
        raise EusLispError(f"{form.position}: {function!r} is not a function")

    def call_closure(self, closure, args, form, extra=None, parent_env=None):
        spec = closure.spec
        env = Env(extra or {}, parent_env or closure.env)
        where = f"{form.position}: ({closure.name} ...)"
        if len(args) < len(spec["required"]):
            raise EusLispError(f"{where}: needs {len(spec['required'])} arguments, got {len(args)}")
        for name, value in zip(spec["required"], args):
            env.bindings[name] = value
        rest = list(args[len(spec["required"]):])
        for name, default in spec["optional"]:
            env.bindings[name] = rest.pop(0) if rest else self.eval(default, env)
        if spec["rest"] is not None:
            env.bindings[spec["rest"]] = list(rest)
        if spec["key"]:
            if len(rest) % 2:
                raise EusLispError(f"{where}: keyword arguments come in pairs")
            given = {rest[i]: rest[i + 1] for i in range(0, len(rest), 2)}
            known = {keyword for keyword, _, _ in spec["key"]}
            unknown = [k for k in given if k not in known]
            if unknown and not spec["allow"]:
                raise EusLispError(f"{where}: unknown keyword {unknown[0]}")
            for keyword, name, default in spec["key"]:
                env.bindings[name] = given[keyword] if keyword in given else self.eval(default, env)
        elif rest and spec["rest"] is None and not spec["optional"]:
            raise EusLispError(f"{where}: takes {len(spec['required'])} arguments, got {len(args)}")
        for name, default in spec["aux"]:
            env.bindings[name] = self.eval(default, env)
        return self.progn(closure.body, env)

    def progn(self, body, env):
        result = NIL
        for form in body:
            result = self.eval(form, env)
        return result

    # ------------------------------------------------------------------ messages
    def warn(self, where, message):
        """A problem the reader works around: kept in `warnings`, one line each, for the caller to show."""
        self.warnings.append(f"{getattr(where, 'position', where)}: {message}")

    def send(self, obj, selector, args, form, start_class=None):
        self.calling = form
        if not (isinstance(selector, Symbol) and selector.is_keyword):
            raise EusLispError(f"{form.position}: send needs a keyword selector, got {selector!r}")
        cls = start_class or self.class_of(obj)
        if cls is None:
            raise EusLispError(f"{form.position}: cannot send {selector} to {_describe(obj)}")
        owner, method = cls.find_method(selector)
        if method is None:
            raise EusLispError(f"{form.position}: {cls.name} has no method {selector} "
                               "(outside the subset this reader evaluates)")
        if isinstance(method, Closure):
            env = Env({"self": obj, "__method_class__": owner}, SlotEnv(obj, method.env))
            return self.call_closure(method, args, form, parent_env=env)
        return method(obj, list(args))


def _describe(value):
    return type(value).__name__ if not isinstance(value, Symbol) else f"symbol {value}"


# ---------------------------------------------------------------------- special forms

def _special_forms():
    def quote(interp, form, env):
        return form[1]

    def function(interp, form, env):
        target = form[1]
        if isinstance(target, SList):
            return interp.eval(target, env)
        return interp.function_value(target, env, form)

    def lambda_(interp, form, env):
        return Closure("lambda", form[1], form[2:], env, form.position)

    def setq(interp, form, env):
        value = NIL
        for name, expr in zip(form[1::2], form[2::2]):
            value = interp.eval(expr, env)
            found = env.find(name) or interp.globals
            found.bindings[name] = value
        return value

    def let(interp, form, env, sequential=False):
        new = Env(parent=env)
        for binding in form[1]:
            name, expr = (binding[0], binding[1] if len(binding) > 1 else NIL) if isinstance(binding, list) \
                else (binding, NIL)
            new.bindings[name] = interp.eval(expr, new if sequential else env)
        return interp.progn(form[2:], new)

    def progn(interp, form, env):
        return interp.progn(form[1:], env)

    def if_(interp, form, env):
        if truthy(interp.eval(form[1], env)):
            return interp.eval(form[2], env)
        return interp.progn(form[3:], env)

    def when(interp, form, env):
        return interp.progn(form[2:], env) if truthy(interp.eval(form[1], env)) else NIL

    def unless(interp, form, env):
        return NIL if truthy(interp.eval(form[1], env)) else interp.progn(form[2:], env)

    def cond(interp, form, env):
        for clause in form[1:]:
            test = interp.eval(clause[0], env)
            if truthy(test):
                return interp.progn(clause[1:], env) if len(clause) > 1 else test
        return NIL

    def and_(interp, form, env):
        value = T
        for expr in form[1:]:
            value = interp.eval(expr, env)
            if not truthy(value):
                return NIL
        return value

    def or_(interp, form, env):
        for expr in form[1:]:
            value = interp.eval(expr, env)
            if truthy(value):
                return value
        return NIL

    def dolist(interp, form, env):
        name, items = form[1][0], interp.eval(form[1][1], env)
        new = Env(parent=env)
        for item in (items if truthy(items) else []):
            new.bindings[name] = item
            interp.progn(form[2:], new)
        return NIL

    def dotimes(interp, form, env):
        name, count = form[1][0], interp.eval(form[1][1], env)
        new = Env(parent=env)
        for i in range(int(count)):
            new.bindings[name] = i
            interp.progn(form[2:], new)
        return NIL

    def defun(interp, form, env):
        interp.functions[form[1]] = Closure(form[1], form[2], form[3:], interp.globals, form.position)
        return form[1]

    def defvar(interp, form, env):
        if interp.globals.find(form[1]) is None:
            interp.globals.bindings[form[1]] = interp.eval(form[2], env) if len(form) > 2 else NIL
        return form[1]

    def defclass(interp, form, env):
        _, options = split_keywords(list(form[2:]), f"{form.position}: defclass")
        superclass = options.get(":super", symbol("object"))
        if superclass not in interp.classes:
            raise EusLispError(f"{form.position}: defclass {form[1]}: unknown superclass '{superclass}'")
        slots = [s[0] if isinstance(s, list) else s for s in (options.get(":slots") or [])]
        interp.define_class(form[1], superclass, slots)
        return interp.classes[form[1]]

    def defmethod(interp, form, env):
        if form[1] not in interp.classes:
            raise EusLispError(f"{form.position}: defmethod for unknown class '{form[1]}'")
        cls = interp.classes[form[1]]
        for method in form[2:]:
            cls.methods[method[0]] = Closure(f"{form[1]} {method[0]}", method[1], method[2:], interp.globals,
                                             getattr(method, "position", form.position))
        return form[1]

    def send(interp, form, env, spread=False):
        obj = interp.eval(form[1], env)
        args = [interp.eval(a, env) for a in form[3:]]
        if spread:
            args = args[:-1] + list(args[-1] if truthy(args[-1]) else [])
        return interp.send(obj, form[2], args, form)

    def send_super(interp, form, env, spread=False):
        self_env = env.find("self")
        if self_env is None or "__method_class__" not in self_env.bindings:
            raise EusLispError(f"{form.position}: send-super outside a method")
        args = [interp.eval(a, env) for a in form[2:]]
        if spread:
            args = args[:-1] + list(args[-1] if truthy(args[-1]) else [])
        owner = self_env.bindings["__method_class__"]
        return interp.send(self_env.bindings["self"], form[1], args, form, start_class=owner.superclass)

    def instance(interp, form, env, spread=False):
        cls = interp.eval(form[1], env)
        if not isinstance(cls, LispClass):
            raise EusLispError(f"{form.position}: instance of {form[1]}, which is not a class")
        obj = interp.instantiate(cls)
        if len(form) > 2:
            args = [interp.eval(a, env) for a in form[3:]]
            if spread:
                args = args[:-1] + list(args[-1] if truthy(args[-1]) else [])
            interp.send(obj, form[2], args, form)
        return obj

    def load(interp, form, env):
        name = interp.eval(form[1], env)
        path = interp.resolve(str(name), form.position)
        return interp.load_file(path)

    def require(interp, form, env):
        module = form[1][1] if isinstance(form[1], list) else form[1]
        if module in interp.provided:
            return T
        name = interp.eval(form[2], env) if len(form) > 2 else str(module).lstrip(":")
        path = interp.resolve(str(name), form.position)
        if path not in interp.loaded:
            interp.load_file(path)
        interp.provided.add(module)
        return T

    def provide(interp, form, env):
        module = form[1][1] if isinstance(form[1], list) else form[1]
        interp.provided.add(module)
        return T

    forms = {
        "quote": quote, "function": function, "lambda": lambda_, "setq": setq,
        "let": let, "let*": lambda i, f, e: let(i, f, e, sequential=True), "progn": progn,
        "if": if_, "when": when, "unless": unless, "cond": cond, "and": and_, "or": or_,
        "dolist": dolist, "dotimes": dotimes, "defun": defun, "defvar": defvar, "defparameter": defvar,
        "defclass": defclass, "defmethod": defmethod,
        "send": send, "send*": lambda i, f, e: send(i, f, e, spread=True),
        "send-super": send_super, "send-super*": lambda i, f, e: send_super(i, f, e, spread=True),
        "instance": instance, "instance*": lambda i, f, e: instance(i, f, e, spread=True),
        "load": load, "require": require, "provide": provide,
    }
    return {symbol(name): handler for name, handler in forms.items()}


# ---------------------------------------------------------------------- functions

def _numbers(args, name):
    for arg in args:
        if isinstance(arg, bool) or not isinstance(arg, (int, float, np.floating, np.integer, np.ndarray)):
            raise ValueError(f"{name} takes numbers, got {_describe(arg)}")
    return args


def _arith(op, name):
    def apply(args):
        _numbers(args, name)
        if not args:
            return 0 if name in "+-" else 1
        if len(args) == 1 and name == "-":
            return -args[0]
        if len(args) == 1 and name == "/":
            return 1.0 / args[0]
        result = args[0]
        for arg in args[1:]:
            result = op(result, arg)
        return result
    return apply


def _listify(value):
    return [] if not truthy(value) else list(value)


def _builtin_functions(interp):
    def float_vector(args):
        return np.array(_numbers(args, "float-vector"), dtype=float)

    def mapcar(args):
        function, lists = args[0], [_listify(a) for a in args[1:]]
        return [interp.apply(function, list(items), _NOWHERE) for items in zip(*lists)]

    def send_all(args):
        return [interp.send(obj, args[1], list(args[2:]), _NOWHERE) for obj in _listify(args[0])]

    def funcall(args):
        return interp.apply(args[0], list(args[1:]), _NOWHERE)

    def apply_(args):
        return interp.apply(args[0], list(args[1:-1]) + _listify(args[-1]), _NOWHERE)

    def compare(op):
        return lambda args: T if all(op(a, b) for a, b in zip(_numbers(args, "compare"), args[1:])) else NIL

    def get(args):
        return args[0].properties.get(args[1], NIL)

    table = {
        "+": _arith(lambda a, b: a + b, "+"), "-": _arith(lambda a, b: a - b, "-"),
        "*": _arith(lambda a, b: a * b, "*"), "/": _arith(lambda a, b: a / b, "/"),
        "=": compare(lambda a, b: a == b), "<": compare(lambda a, b: a < b), ">": compare(lambda a, b: a > b),
        "<=": compare(lambda a, b: a <= b), ">=": compare(lambda a, b: a >= b),
        "sin": lambda a: math.sin(a[0]), "cos": lambda a: math.cos(a[0]), "tan": lambda a: math.tan(a[0]),
        "atan": lambda a: math.atan2(a[0], a[1]) if len(a) > 1 else math.atan(a[0]),
        "sqrt": lambda a: math.sqrt(a[0]), "abs": lambda a: abs(a[0]),
        "min": lambda a: min(_numbers(a, "min")), "max": lambda a: max(_numbers(a, "max")),
        "float": lambda a: float(a[0]),
        "deg2rad": lambda a: math.radians(a[0]), "rad2deg": lambda a: math.degrees(a[0]),
        "list": lambda a: list(a), "cons": lambda a: [a[0]] + _listify(a[1]),
        "car": lambda a: _listify(a[0])[0] if truthy(a[0]) else NIL,
        "cdr": lambda a: _listify(a[0])[1:] if truthy(a[0]) else NIL,
        "cadr": lambda a: _listify(a[0])[1], "caddr": lambda a: _listify(a[0])[2],
        "first": lambda a: _listify(a[0])[0], "second": lambda a: _listify(a[0])[1],
        "third": lambda a: _listify(a[0])[2],
        "elt": lambda a: a[0][int(a[1])], "nth": lambda a: _listify(a[1])[int(a[0])],
        "length": lambda a: len(_listify(a[0])) if not isinstance(a[0], (str, np.ndarray)) else len(a[0]),
        "append": lambda a: [x for lst in a for x in _listify(lst)],
        "nconc": lambda a: [x for lst in a for x in _listify(lst)],
        "reverse": lambda a: list(reversed(_listify(a[0]))),
        "null": lambda a: T if not truthy(a[0]) else NIL, "not": lambda a: T if not truthy(a[0]) else NIL,
        "eq": lambda a: T if a[0] is a[1] or (isinstance(a[0], Symbol) and a[0] == a[1]) else NIL,
        "equal": lambda a: T if _equal(a[0], a[1]) else NIL,
        "float-vector": float_vector, "mapcar": mapcar, "send-all": send_all,
        "funcall": funcall, "apply": apply_, "get": get,
        "v+": lambda a: np.asarray(a[0], float) + np.asarray(a[1], float),
        "v-": lambda a: np.asarray(a[0], float) - np.asarray(a[1], float),
        "scale": lambda a: float(a[0]) * np.asarray(a[1], float),
        "unit-matrix": lambda a: np.eye(int(a[0]) if a else 3),
        "rotation-matrix": lambda a: geo.axis_rotation(a[0], a[1]),
        "derivedp": lambda a: T if (interp.class_of(a[0]) and interp.class_of(a[0]).derives_from(a[1].name)) else NIL,
    }
    return {symbol(name): fn for name, fn in table.items()}


def _equal(a, b):
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.shape == b.shape and np.all(a == b)
    return a == b


class _Nowhere:
    position = "<inside a call>"


_NOWHERE = _Nowhere()


# ---------------------------------------------------------------------- geometry classes

def _frame_arg(args, index):
    return args[index] if len(args) > index else symbol(":local")


def _coords_matrix(value):
    if not isinstance(value, geo.Coords):
        raise ValueError(f"expected coordinates, got {_describe(value)}")
    return value.world()


def _coords_options(keywords):
    rotation = keywords.get(":rot")
    if ":rpy" in keywords:
        rpy = [float(v) for v in keywords[":rpy"]]
        if len(rpy) != 3:
            raise ValueError(":rpy needs (yaw pitch roll)")
        rotation = geo.rpy_matrix(*rpy)
    position = keywords.get(":pos")
    name = keywords.get(":name")
    return geo.make_matrix(position, rotation), (str(name).lstrip(":") if name is not None else None)


def _define_geometry_classes(interp):
    coords_keys = {":pos", ":rot", ":rpy", ":name"}
    interp.define_class("object", factory=lambda: _Plain())
    interp.define_class("propertied-object", "object")
    interp.define_class("coordinates", "propertied-object", factory=lambda: geo.PlainCoords())
    interp.define_class("cascaded-coords", "coordinates", factory=lambda: geo.Coords())
    interp.define_class("body", "cascaded-coords", factory=lambda: geo.Body(np.zeros((0, 3))))
    interp.define_class("faceset", "body")
    interp.define_class("bodyset-link", "cascaded-coords", factory=lambda: geo.BodysetLink())
    interp.define_class("cascaded-link", "cascaded-coords", factory=lambda: geo.CascadedLink())
    interp.define_class("scene-model", "cascaded-coords", factory=lambda: geo.SceneModel("scene", []))
    interp.define_class("face", "object", factory=lambda: _Face())
    interp.define_class("hole", "face")
    interp.define_class("joint", "object", factory=lambda: geo.Joint({}))
    for name in ("rotational-joint", "linear-joint", "wheel-joint", "omniwheel-joint", "sphere-joint"):
        interp.define_class(name, "joint")

    def method(class_name, selector):
        def register(function):
            interp.classes[class_name].methods[symbol(selector)] = function
            return function
        return register

    @method("object", ":init")
    def _object_init(obj, args):
        return obj

    @method("coordinates", ":init")
    def _coords_init(obj, args):
        _, keywords = split_keywords(args, ":init")
        obj.local, obj.name = _coords_options({k: v for k, v in keywords.items() if k in coords_keys})
        return obj

    def property_methods(class_name):
        @method(class_name, ":name")
        def _name(obj, args):
            if args:
                obj.name = str(args[0]).lstrip(":")
            return obj.name if obj.name is not None else NIL

        @method(class_name, ":put")
        def _put(obj, args):
            obj.properties[args[0]] = args[1]
            return args[1]

        @method(class_name, ":get")
        def _get(obj, args):
            return obj.properties.get(args[0], NIL)

    property_methods("coordinates")

    simple = {
        ":newcoords": lambda o, a: o.newcoords(_coords_matrix(a[0]) if isinstance(a[0], geo.Coords)
                                               else geo.make_matrix(a[1], a[0])),
        ":transform": lambda o, a: o.transform(_coords_matrix(a[0]), _frame_arg(a, 1)),
        ":move-to": lambda o, a: o.move_to(_coords_matrix(a[0]), _frame_arg(a, 1)),
        ":locate": lambda o, a: o.locate(a[0], _frame_arg(a, 1)),
        ":translate": lambda o, a: o.translate(a[0], _frame_arg(a, 1)),
        ":rotate": lambda o, a: o.rotate(a[0], a[1], _frame_arg(a, 2)),
    }
    for selector, function in simple.items():
        def wrapped(obj, args, function=function):
            function(obj, args)
            return obj
        interp.classes["coordinates"].methods[symbol(selector)] = wrapped
    interp.classes["coordinates"].methods[symbol(":assoc")] = lambda o, a: (o.assoc(a[0]), a[0])[1]
    interp.classes["coordinates"].methods[symbol(":worldcoords")] = \
        lambda o, a: geo.PlainCoords(o.world().copy(), o.name)
    interp.classes["coordinates"].methods[symbol(":copy-worldcoords")] = \
        interp.classes["coordinates"].methods[symbol(":worldcoords")]
    interp.classes["coordinates"].methods[symbol(":worldpos")] = lambda o, a: o.world()[:3, 3].copy()
    interp.classes["coordinates"].methods[symbol(":worldrot")] = lambda o, a: o.world()[:3, :3].copy()
    interp.classes["coordinates"].methods[symbol(":pos")] = lambda o, a: o.local[:3, 3].copy()
    interp.classes["coordinates"].methods[symbol(":rot")] = lambda o, a: o.local[:3, :3].copy()
    interp.classes["coordinates"].methods[symbol(":parent")] = lambda o, a: o.parent if o.parent else NIL
    interp.classes["coordinates"].methods[symbol(":bodies")] = lambda o, a: o.bodies()

    @method("body", ":set-color")
    def _set_color(obj, args):
        colour = args[0] if args else NIL
        if isinstance(colour, Symbol) and colour.is_keyword:
            named = named_colour(colour)
            if named is None:
                interp.warn(interp.calling, f"no colour named {colour} (X11 names); EusLisp's default grey is used")
            colour = DEFAULT_COLOUR.copy() if named is None else named
        elif not truthy(colour):  # :set-color (list): EusLisp's default
            colour = DEFAULT_COLOUR.copy()
        obj.color = np.asarray(colour, dtype=float).reshape(-1)[:3]
        obj.properties[symbol(":face-color")] = obj.color
        return obj

    @method("body", ":faces")
    def _faces(obj, args):
        return list(getattr(obj, "faces", []))

    @method("body", ":paste-texture-to-face")
    def _paste_texture(obj, args):
        return obj  # appearance only: the texture image is not read

    @method("body", ":vertices")
    def _vertices(obj, args):
        return list(obj.world_vertices())

    @method("face", ":init")
    def _face_init(obj, args):
        _, keywords = split_keywords(args, "face :init")
        vertices = [np.asarray(v, dtype=float) for v in _listify(keywords.get(":vertices"))]
        if not vertices or any(v.shape != (3,) for v in vertices):
            raise ValueError("face :init :vertices needs a list of 3-vectors")
        holes = _listify(keywords.get(":holes"))
        if not all(isinstance(h, _Face) for h in holes):
            raise ValueError("face :init :holes needs a list of holes")
        if len(vertices) < 3:
            # JSK's converted meshes have some; irteusgl keeps the vertex in its body, and so does this reader
            interp.warn(interp.calling, f"a face of {len(vertices)} vertex{'es' if len(vertices) > 1 else ''} "
                                        "is no polygon: skipped, its vertices kept in the body")
        obj.vertices, obj.holes, obj.degenerate = np.array(vertices), holes, len(vertices) < 3
        return obj

    @method("faceset", ":init")
    def _faceset_init(obj, args):
        _, keywords = split_keywords(args, "faceset :init")
        faces = _listify(keywords.get(":faces"))
        if not faces or not all(isinstance(f, _Face) for f in faces):
            raise ValueError("faceset :init :faces needs a list of faces")
        # a hole lies inside its face, so the body's extent is that of the faces' outlines
        obj.vertices = np.vstack([f.vertices for f in faces])
        obj.faces = [f for f in faces if not f.degenerate]
        return obj

    @method("bodyset-link", ":init")
    def _link_init(obj, args):
        positional, keywords = split_keywords(args, "bodyset-link :init")
        if positional:
            obj.local = _coords_matrix(positional[0]).copy()
        name = keywords.get(":name")
        obj.name = str(name).lstrip(":") if name is not None else None
        bodies = _listify(keywords.get(":bodies"))
        if not all(isinstance(body, geo.Body) for body in bodies):
            raise ValueError("bodyset-link :bodies holds something that is not a body")
        obj.set_bodies(bodies)
        return obj

    @method("cascaded-link", ":init")
    def _link_model_init(obj, args):
        _, keywords = split_keywords(args, "cascaded-link :init")
        return _coords_init(obj, [x for k, v in keywords.items() if k in coords_keys for x in (k, v)])

    @method("cascaded-link", ":init-ending")
    def _init_ending(obj, args):
        return obj

    @method("cascaded-link", ":links")
    def _links(obj, args):
        return obj.slots.get("links", [])

    @method("joint", ":init")
    def _joint_init(obj, args):
        obj.options = split_keywords(args, "joint :init")[1]
        return obj

    @method("scene-model", ":init")
    def _scene_init(obj, args):
        _, keywords = split_keywords(args, "scene-model :init")
        name = keywords.get(":name", "scene")
        geo.SceneModel.__init__(obj, str(name), _listify(keywords.get(":objects")))
        return obj

    @method("scene-model", ":objects")
    def _scene_objects(obj, args):
        return list(obj.objects)

    @method("scene-model", ":spots")
    def _scene_spots(obj, args):
        return obj.spots()

    def find_named(items, name):
        for item in items:
            if item.name == str(name):
                return item
        return NIL

    interp.classes["scene-model"].methods[symbol(":object")] = lambda o, a: find_named(o.things(), a[0])
    interp.classes["scene-model"].methods[symbol(":find-object")] = lambda o, a: find_named(o.objects, a[0])
    interp.classes["scene-model"].methods[symbol(":spot")] = lambda o, a: find_named(o.spots(), a[0])

    def make_coords(cls):
        def build(args):
            _, keywords = split_keywords(args, "make-coords", coords_keys)
            matrix, name = _coords_options(keywords)
            out = cls(matrix, name)
            out.lisp_class = interp.classes[out.lisp_class_name]
            return out
        return build

    def make_body(vertices):
        body = geo.Body(vertices)
        body.lisp_class = interp.classes["body"]
        return body

    def make_cube(args):
        positional, keywords = split_keywords(args, "make-cube", {":name"})
        if len(positional) != 3 or any(float(v) <= 0 for v in positional):
            raise ValueError("make-cube needs three positive sizes")
        body = make_body(geo.cube_vertices(*map(float, positional)))
        body.name = keywords.get(":name")
        return body

    def make_cylinder(args):
        positional, keywords = split_keywords(args, "make-cylinder", {":segments", ":name"})
        if len(positional) != 2 or any(float(v) <= 0 for v in positional):
            raise ValueError("make-cylinder needs a positive radius and height")
        return make_body(geo.cylinder_vertices(float(positional[0]), float(positional[1]),
                                               int(keywords.get(":segments", 12))))

    def transparent(args):
        if not args or not isinstance(args[0], geo.Body):
            raise ValueError("transparent takes a body and an opacity")
        args[0].properties[symbol(":transparency")] = float(args[1]) if len(args) > 1 else 1.0
        return args[0]  # appearance only: a world part has a colour, not an opacity

    interp.functions[symbol("transparent")] = transparent
    interp.functions[symbol("make-coords")] = make_coords(geo.PlainCoords)
    interp.functions[symbol("make-cascoords")] = make_coords(geo.Coords)
    interp.functions[symbol("make-cube")] = make_cube
    interp.functions[symbol("make-cylinder")] = make_cylinder


class _Plain:
    """An instance of a user class that derives from no geometry class."""

    def __init__(self):
        self.slots = {}
        self.properties = {}
        self.name = None


class _Face:
    def __init__(self):
        self.vertices = np.zeros((0, 3))
        self.holes, self.degenerate = [], False
