"""Immutable value classes that are cheap to declare.

``ocplan solve`` on a small problem is dominated by start-up, and a
``@dataclass`` costs 0.5-1 ms at import because it generates and ``exec``\\ s
source for each of its methods.  A ``Record`` is declared the same way and
behaves like ``@dataclass(frozen=True, slots=True)`` for what ocplan uses, with
no generated source::

    class Atom(Record):
        predicate: str
        args: tuple = ()
        span: Span | None = field(default=None, compare=False, repr=False)

    a = Atom("on", ("a", "b"))          # positional or keyword, defaults
    a == Atom("on", ("a", "b"), span=s)  # True: span is not compared
    a.replace(predicate="clear")        # a new Atom, like dataclasses.replace

* fields are the annotated names of the class body, in order (not ``_x`` nor
  ``replace``); the instances have ``__slots__`` and no ``__dict__``; a record
  class cannot extend another;
* ``==`` and ``hash`` use the compared fields and need the same class; ``repr``
  shows the fields not marked ``repr=False``; assigning raises ``FrozenError``;
* ``replace(**changes)`` copies with some fields changed; ``fields(obj)``
  lists the field names; instances pickle and copy.

How ``__init__`` is made without generating source: this module has one
hand-written template per number of fields (``_init_3(self, a0, a1, a2)`` sets
three slots through the setters held in its closure).  A record class gets a
copy of the template whose parameters are renamed to its field names
(``CodeType.replace(co_varnames=...)``), with its defaults and its own slot
setters, so construction is as fast as a hand-written ``__init__``.  ``==``
and ``hash`` are made the same way from templates reading placeholder
attributes ``f0, f1, ...``, renamed to the compared fields
(``CodeType.replace(co_names=...)``).
"""
from __future__ import annotations

from operator import attrgetter
from types import CellType, FunctionType
TYPE_CHECKING = False
if TYPE_CHECKING:  # typing costs 4.5 ms at start-up; annotations only need it for checkers
    from typing import Any

__all__ = ["Record", "MutableRecord", "field", "fields", "replace", "FrozenError"]


class FrozenError(AttributeError):
    """Raised on an attempt to assign or delete a field of a record."""


_MISSING = object()


class _Field:
    __slots__ = ("default", "compare", "repr")

    def __init__(self, default: Any, compare: bool, repr: bool) -> None:
        self.default, self.compare, self.repr = default, compare, repr


def field(*, default: Any = _MISSING, compare: bool = True, repr: bool = True) -> Any:
    """A field's options: its ``default``, and whether ``==``/``hash`` (``compare``)
    and ``repr`` look at it.  Defaults must be immutable (they are shared)."""
    return _Field(default, compare, repr)


# --------------------------------------------------------------------------- __init__ templates

def _templates() -> tuple[FunctionType, ...]:
    # s0 ... s7 are closure cells; each record's copy of a template gets its
    # own cells, holding the ``__set__`` of its slot descriptors.
    s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = None

    def _init_0(self):
        pass

    def _init_1(self, a0):
        s0(self, a0)

    def _init_2(self, a0, a1):
        s0(self, a0)
        s1(self, a1)

    def _init_3(self, a0, a1, a2):
        s0(self, a0)
        s1(self, a1)
        s2(self, a2)

    def _init_4(self, a0, a1, a2, a3):
        s0(self, a0)
        s1(self, a1)
        s2(self, a2)
        s3(self, a3)

    def _init_5(self, a0, a1, a2, a3, a4):
        s0(self, a0)
        s1(self, a1)
        s2(self, a2)
        s3(self, a3)
        s4(self, a4)

    def _init_6(self, a0, a1, a2, a3, a4, a5):
        s0(self, a0)
        s1(self, a1)
        s2(self, a2)
        s3(self, a3)
        s4(self, a4)
        s5(self, a5)

    def _init_7(self, a0, a1, a2, a3, a4, a5, a6):
        s0(self, a0)
        s1(self, a1)
        s2(self, a2)
        s3(self, a3)
        s4(self, a4)
        s5(self, a5)
        s6(self, a6)

    def _init_8(self, a0, a1, a2, a3, a4, a5, a6, a7):
        s0(self, a0)
        s1(self, a1)
        s2(self, a2)
        s3(self, a3)
        s4(self, a4)
        s5(self, a5)
        s6(self, a6)
        s7(self, a7)

    return (_init_0, _init_1, _init_2, _init_3, _init_4, _init_5, _init_6, _init_7, _init_8)


_TEMPLATES = _templates()


def _compare_templates() -> tuple[tuple[FunctionType, ...], tuple[FunctionType, ...]]:
    # f0 ... f7 are placeholder attribute names; a record's copy renames
    # them to its compared fields (CodeType.replace(co_names=...)).
    def _eq_0(self, other):
        if other.__class__ is self.__class__:
            return True
        return NotImplemented

    def _eq_1(self, other):
        if other.__class__ is self.__class__:
            return (self.f0,) == (other.f0,)
        return NotImplemented

    def _eq_2(self, other):
        if other.__class__ is self.__class__:
            return (self.f0, self.f1) == (other.f0, other.f1)
        return NotImplemented

    def _eq_3(self, other):
        if other.__class__ is self.__class__:
            return (self.f0, self.f1, self.f2) == (other.f0, other.f1, other.f2)
        return NotImplemented

    def _eq_4(self, other):
        if other.__class__ is self.__class__:
            return (self.f0, self.f1, self.f2, self.f3) == (other.f0, other.f1, other.f2, other.f3)
        return NotImplemented

    def _eq_5(self, other):
        if other.__class__ is self.__class__:
            return (self.f0, self.f1, self.f2, self.f3, self.f4) == (other.f0, other.f1, other.f2, other.f3, other.f4)
        return NotImplemented

    def _eq_6(self, other):
        if other.__class__ is self.__class__:
            return (self.f0, self.f1, self.f2, self.f3, self.f4, self.f5) == (other.f0, other.f1, other.f2, other.f3, other.f4, other.f5)
        return NotImplemented

    def _eq_7(self, other):
        if other.__class__ is self.__class__:
            return (self.f0, self.f1, self.f2, self.f3, self.f4, self.f5, self.f6) == (other.f0, other.f1, other.f2, other.f3, other.f4, other.f5, other.f6)
        return NotImplemented

    def _eq_8(self, other):
        if other.__class__ is self.__class__:
            return (self.f0, self.f1, self.f2, self.f3, self.f4, self.f5, self.f6, self.f7) == (other.f0, other.f1, other.f2, other.f3, other.f4, other.f5, other.f6, other.f7)
        return NotImplemented

    def _hash_0(self):
        return hash(())

    def _hash_1(self):
        return hash((self.f0,))

    def _hash_2(self):
        return hash((self.f0, self.f1))

    def _hash_3(self):
        return hash((self.f0, self.f1, self.f2))

    def _hash_4(self):
        return hash((self.f0, self.f1, self.f2, self.f3))

    def _hash_5(self):
        return hash((self.f0, self.f1, self.f2, self.f3, self.f4))

    def _hash_6(self):
        return hash((self.f0, self.f1, self.f2, self.f3, self.f4, self.f5))

    def _hash_7(self):
        return hash((self.f0, self.f1, self.f2, self.f3, self.f4, self.f5, self.f6))

    def _hash_8(self):
        return hash((self.f0, self.f1, self.f2, self.f3, self.f4, self.f5, self.f6, self.f7))

    return ((_eq_0, _eq_1, _eq_2, _eq_3, _eq_4, _eq_5, _eq_6, _eq_7, _eq_8),
            (_hash_0, _hash_1, _hash_2, _hash_3, _hash_4, _hash_5, _hash_6, _hash_7, _hash_8))


_EQ_TEMPLATES, _HASH_TEMPLATES = _compare_templates()

def _make_init(cls: type, names: tuple[str, ...], defaults: tuple) -> FunctionType:
    """``cls.__init__(self, <names>)``, the last ``len(defaults)`` optional."""
    setters = [getattr(cls, name).__set__ for name in names]
    if len(names) < len(_TEMPLATES):
        template = _TEMPLATES[len(names)].__code__
        code = template.replace(co_varnames=("self", *names), co_name="__init__")
        if hasattr(code, "co_qualname"):  # Python 3.11+: used in error messages
            code = code.replace(co_qualname=f"{cls.__qualname__}.__init__")
        # Cells in the order the code lists its free variables (s0, s1, ...).
        closure = tuple(CellType(setters[int(v[1:])]) for v in code.co_freevars) or None
        init = FunctionType(code, {}, "__init__", defaults or None, closure)
    else:
        init = _generic_init(cls.__qualname__, names, defaults, setters)
    init.__qualname__ = f"{cls.__qualname__}.__init__"
    init.__module__ = cls.__module__
    return init


def _make_compare(qualname: str, module: str, compared: tuple[str, ...]
                  ) -> tuple[Any, Any] | None:
    """``__eq__`` and ``__hash__`` over ``compared`` from the templates, or None
    for more compared fields than they cover (the base class's then serve)."""
    if len(compared) >= len(_EQ_TEMPLATES):
        return None
    placeholder = {f"f{i}": name for i, name in enumerate(compared)}
    made = []
    for method, template in (("__eq__", _EQ_TEMPLATES[len(compared)]),
                             ("__hash__", _HASH_TEMPLATES[len(compared)])):
        code = template.__code__
        code = code.replace(co_names=tuple(placeholder.get(n, n) for n in code.co_names))
        fn = FunctionType(code, template.__globals__, method)
        fn.__qualname__ = f"{qualname}.{method}"
        fn.__module__ = module
        made.append(fn)
    return made[0], made[1]


def _generic_init(qualname: str, names: tuple[str, ...], defaults: tuple,
                  setters: list) -> Any:
    """A slower ``__init__`` for records with more fields than the templates
    cover (built rarely: a few per task)."""
    n, first_default = len(names), len(names) - len(defaults)

    def __init__(self, *args, **kwargs):
        if len(args) > n:
            raise TypeError(f"{qualname}() takes {n} arguments but {len(args)} were given")
        values = list(args)
        for i in range(len(args), n):
            name = names[i]
            if name in kwargs:
                values.append(kwargs.pop(name))
            elif i >= first_default:
                values.append(defaults[i - first_default])
            else:
                raise TypeError(f"{qualname}() missing argument {name!r}")
        if kwargs:
            name = next(iter(kwargs))
            what = "got multiple values for" if name in names else "got an unexpected keyword"
            raise TypeError(f"{qualname}() {what} argument {name!r}")
        for setter, value in zip(setters, values):
            setter(self, value)

    return __init__


# --------------------------------------------------------------------------- the base class

class _RecordMeta(type):
    """Turns the annotated names of a class body into slots, an ``__init__``
    and the getters ``==``, ``hash`` and ``repr`` use."""

    def __new__(mcls, name, bases, ns, **kwargs):
        if "_fields" in ns:  # Record itself
            return super().__new__(mcls, name, bases, ns, **kwargs)
        if any(getattr(b, "_fields", ()) for b in bases):
            raise TypeError(f"{name}: a record class cannot extend a record that has fields")
        names = tuple(ns.get("__annotations__", {}))
        defaults: list = []
        compared: list[str] = []
        shown: list[str] = []
        for f in names:
            if f.startswith("_") or f == "replace":  # would hide the machinery
                raise TypeError(f"{name}: {f!r} cannot be a record field name")
            spec = ns.pop(f, _MISSING)
            if not isinstance(spec, _Field):
                spec = _Field(spec, True, True)
            if spec.default is not _MISSING:
                defaults.append(spec.default)
            elif defaults:
                raise TypeError(f"{name}: field {f!r} without a default follows one with a default")
            if spec.compare:
                compared.append(f)
            if spec.repr:
                shown.append(f)
        ns["__slots__"] = names
        ns["__match_args__"] = names
        ns["_fields"] = names
        ns["_shown"] = tuple(shown)
        # attrgetter of one name gives the bare value: fine for == and hash
        # (used only by records with more compared fields than the templates).
        ns["_key"] = attrgetter(*compared) if compared else _no_key
        ns["_values"] = attrgetter(*names) if len(names) > 1 else (
            (lambda obj: (getattr(obj, names[0]),)) if names else _no_key)
        if "__eq__" not in ns and "__hash__" not in ns:
            compare = _make_compare(ns.get("__qualname__", name), ns.get("__module__", ""),
                                    tuple(compared))
            if compare is not None:
                ns["__eq__"], ns["__hash__"] = compare
        cls = super().__new__(mcls, name, bases, ns, **kwargs)
        if "__init__" not in ns:  # needs the class's slot descriptors
            cls.__init__ = _make_init(cls, names, tuple(defaults))
        return cls


def _no_key(obj: Any) -> tuple:
    return ()


class Record(metaclass=_RecordMeta):
    """Base of immutable value classes; see the module docstring."""

    __slots__ = ()
    _fields: tuple[str, ...] = ()

    # Records with up to 8 compared fields get faster copies of the templates.
    def __eq__(self, other: object) -> bool:
        if other.__class__ is self.__class__:
            return self._key(self) == self._key(other)
        return NotImplemented

    def __hash__(self) -> int:
        return hash(self._key(self))

    def __repr__(self) -> str:
        parts = ", ".join(f"{f}={getattr(self, f)!r}" for f in self._shown)
        return f"{self.__class__.__qualname__}({parts})"

    def __setattr__(self, name: str, value: Any) -> None:
        raise FrozenError(f"cannot assign to field {name!r} of a {self.__class__.__name__}")

    def __delattr__(self, name: str) -> None:
        raise FrozenError(f"cannot delete field {name!r} of a {self.__class__.__name__}")

    def __reduce__(self):
        # Rebuilt through __init__ (slots without __dict__, and assignment refused).
        return self.__class__, self._values(self)

    def replace(self, **changes: Any):
        """A copy with the named fields changed (``dataclasses.replace``)."""
        for name in self._fields:
            if name not in changes:
                changes[name] = getattr(self, name)
        return self.__class__(**changes)


def fields(obj: Record | type) -> tuple[str, ...]:
    """The field names of a record or record class, in declaration order."""
    return obj._fields


def replace(obj: Record, /, **changes: Any) -> Record:
    """``obj.replace(**changes)``, as a function (like ``dataclasses.replace``)."""
    return obj.replace(**changes)


class MutableRecord:
    """Base of mutable result classes: ``==`` and ``repr`` over ``__slots__``,
    like a (non-frozen) dataclass, without a dataclass's start-up cost."""

    __slots__ = ()

    def __eq__(self, other: object) -> bool:
        if other.__class__ is self.__class__:
            return all(getattr(self, f) == getattr(other, f) for f in self.__slots__)
        return NotImplemented

    __hash__ = None  # mutable

    def __repr__(self) -> str:
        parts = ", ".join(f"{f}={getattr(self, f)!r}" for f in self.__slots__)
        return f"{self.__class__.__qualname__}({parts})"
