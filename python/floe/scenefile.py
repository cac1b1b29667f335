"""Scene files: a :class:`floe.Scene` or :class:`floe.BodyScene` as TOML, with an exact round trip.

A scene records its constructor arguments and every public builder call as it happens (the
:func:`recorded` decorator). Writing serialises that record; reading replays it through the
same public methods, so every check of the input stays in one place. A file looks like::

    kind = "fluid"                 # "fluid" (floe.Scene) or "bodies" (floe.BodyScene)
    version = 1                    # optional; the only version so far

    [scene]                        # the constructor's arguments (left out: its defaults)
    dim = 2
    dx = 0.01

    [[build]]                      # one table per builder call, in order
    call = "add_box_walls"
    lower = [0.0, 0.0]
    upper = [2.0, 1.0]

    [[build]]
    call = "fill_box"
    lower = [0.0, 0.0]
    upper = [0.5, 0.5]

Argument names are those of the Python methods; arrays (points, velocities, mesh vertices) are
arrays of numbers (floats written with ``repr``, so they read back bit for bit); an argument
left out takes the method's default. A pyvista surface (``fill_mesh``, ``add_mesh_wall``) is
stored as a table ``{points = [[x, y, z], ...], faces = [3, a, b, c, ...]}`` of its points and
VTK face list. A malformed file raises ``ValueError`` naming the entry, the key and the bad value.
"""

from __future__ import annotations

import functools
import inspect
import numbers
import os
import re
import reprlib
import sys

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

#: The file format version written and read.
VERSION = 1
#: Keys allowed at the top level of a scene file.
TOP_KEYS = ("kind", "version", "scene", "build")
#: Keys of a table that stands for a pyvista surface.
SURFACE_KEYS = frozenset({"points", "faces"})

_SHORT = reprlib.Repr()
_SHORT.maxlist = _SHORT.maxtuple = _SHORT.maxdict = 6
_SHORT.maxstring = _SHORT.maxother = 80


# ----------------------------------------------------------------------------- recording


def recorded(method):
    """Decorator for a scene's ``__init__`` and its public builder methods: once the call
    succeeds, appends ``(name, arguments)`` to the instance's ``_record`` list (``__init__``
    starts the list). Arguments are kept by name as plain data (arrays copied); those left at a
    default of None are dropped. Calls made from inside another recorded call (``fill_polygon``
    calling ``add_fluid``) are not recorded, so a replay makes each of them once."""
    signature = inspect.signature(method)
    name = method.__name__

    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        depth = self.__dict__.get("_record_depth", 0)
        arguments = _bound_arguments(signature, self, args, kwargs) if depth == 0 else None
        self._record_depth = depth + 1
        try:
            result = method(self, *args, **kwargs)
        finally:
            self._record_depth = depth
        if arguments is not None:
            if name == "__init__":
                self._record = [(name, arguments)]
            elif "_record" in self.__dict__:
                self._record.append((name, arguments))
        return result

    wrapper.floe_recorded = True
    return wrapper


def _bound_arguments(signature: inspect.Signature, obj, args, kwargs) -> dict | None:
    """The call's arguments by name as plain data; None when they do not bind (the method then
    raises its own TypeError)."""
    try:
        bound = signature.bind(obj, *args, **kwargs)
    except TypeError:
        return None
    params = signature.parameters
    return {
        key: _snapshot(value)
        for key, value in list(bound.arguments.items())[1:]
        if not (value is None and params[key].default is None)
    }


def _snapshot(value):
    """`value` as plain data owned by the record: arrays copied, numpy scalars as Python
    numbers, tuples as lists, a pyvista surface as ``{"points", "faces"}``."""
    if isinstance(value, np.ndarray):
        return value.copy()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [_snapshot(v) for v in value]
    if isinstance(value, dict):
        return {k: _snapshot(v) for k, v in value.items()}
    if _is_surface(value):
        return {"points": np.array(value.points), "faces": np.array(value.faces)}
    return value


def _is_surface(value) -> bool:
    """Whether `value` is a pyvista surface (PolyData)."""
    return type(value).__module__.startswith("pyvista") and hasattr(value, "faces")


def builder_methods(cls) -> dict[str, inspect.Signature]:
    """The recorded public builder methods of a scene class, by name, with their signatures."""
    found = {}
    for name in dir(cls):
        attr = getattr(cls, name, None)
        if not name.startswith("_") and getattr(attr, "floe_recorded", False):
            found[name] = inspect.signature(attr)
    return found


class SceneFileMixin:
    """Adds :meth:`to_toml` and :meth:`from_toml` to a scene class whose ``__init__`` and builder
    methods are :func:`recorded`."""

    def to_toml(self, path) -> None:
        """Writes the scene (constructor arguments and builder calls) to a TOML file at
        ``path``; :meth:`from_toml` reads it back into an identical scene."""
        save(self, path)

    @classmethod
    def from_toml(cls, path, **options):
        """Reads a scene file written by :meth:`to_toml` (or by hand); ``options`` override the
        file's constructor arguments (e.g. ``threads=2``). ValueError when the file is
        malformed or describes another kind of scene."""
        return load(path, expect=cls, **options)


# -------------------------------------------------------------------------------- kinds


def _kinds() -> dict:
    """Scene classes by the file's ``kind``."""
    from floe.bodies import BodyScene
    from floe.scene import Scene

    return {"fluid": Scene, "bodies": BodyScene}


def kind_of(scene) -> str:
    """The file ``kind`` of a scene object ("fluid" or "bodies")."""
    for kind, cls in _kinds().items():
        if isinstance(scene, cls):
            return kind
    raise ValueError(f"not a floe scene (floe.Scene or floe.BodyScene): {_SHORT.repr(scene)}")


# ------------------------------------------------------------------------------ writing


def to_dict(scene) -> dict:
    """The scene file's content as plain data (what :func:`dumps` writes): ``kind``,
    ``version``, the constructor arguments under ``scene`` and the builder calls under
    ``build``. ValueError when an argument cannot be written to TOML (naming it)."""
    kind = kind_of(scene)
    record = scene.__dict__.get("_record")
    if not record or record[0][0] != "__init__":
        raise ValueError(f"this {type(scene).__name__} has no record of how it was built")
    doc = {"kind": kind, "version": VERSION, "scene": _plain(record[0][1], "[scene]")}
    build = []
    for i, (name, arguments) in enumerate(record[1:]):
        where = f"[[build]] entry {i + 1} ({name})"
        build.append({"call": name, **_plain(arguments, where)})
    if build:
        doc["build"] = build
    return doc


def _plain(value, where: str):
    """`value` as TOML data: arrays as nested lists; ValueError naming `where` for None or an
    object TOML cannot hold."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, dict):
        return {str(k): _plain(v, f"{where}: {k}") for k, v in value.items()}
    if isinstance(value, list):
        return [_plain(v, where) for v in value]
    if isinstance(value, (bool, numbers.Integral, float, str)):
        return value
    if value is None:
        raise ValueError(f"{where}: None (inside an argument) cannot be written to a scene file")
    raise ValueError(f"{where}: a {type(value).__name__} cannot be written to a scene file")


def dumps(scene) -> str:
    """The scene file of ``scene`` as TOML text."""
    import tomli_w

    return _compact_arrays(tomli_w.dumps(to_dict(scene)))


# tomli-w puts every array element on a line of its own; an innermost array of numbers or
# booleans goes on one line instead. Safe as a text edit: tomli-w writes strings on one line
# (newlines escaped), so a newline can only be array layout.
_NUMBER = r"[-+]?(?:[0-9][0-9_.eE+-]*|inf|nan)|true|false"
_INNER_ARRAY = re.compile(rf"\[\n(?:[ ]+(?:{_NUMBER}),\n)+[ ]*\]")


def _compact_arrays(text: str) -> str:
    """Puts every innermost array of numbers of tomli-w's output on one line."""
    def one_line(match: re.Match) -> str:
        items = [line.strip().rstrip(",") for line in match.group(0).splitlines()[1:-1]]
        return "[" + ", ".join(items) + "]"

    return _INNER_ARRAY.sub(one_line, text)


def save(scene, path) -> None:
    """Writes ``scene`` to a TOML file at ``path``."""
    text = dumps(scene)
    with open(os.fspath(path), "w", encoding="utf-8") as f:
        f.write(text)


# ------------------------------------------------------------------------------ reading


def load(path, *, expect=None, **options):
    """The scene (a :class:`floe.Scene` or :class:`floe.BodyScene`, whichever the file's
    ``kind`` says) described by the TOML file at ``path``. ``options`` override constructor
    arguments of the file (e.g. ``threads=2``); ``expect`` (a scene class) makes a file of
    another kind an error. ValueError naming the file, the entry, the key and the bad value
    when the file is malformed."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            text = f.read().decode("utf-8")
    except UnicodeDecodeError as e:
        raise ValueError(f"{path}: not a UTF-8 text file ({e})") from None
    try:
        return loads(text, expect=expect, **options)
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None


def loads(text: str, *, expect=None, **options):
    """The scene described by TOML ``text`` (see :func:`load`)."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"not valid TOML: {e}") from None
    return from_dict(doc, expect=expect, **options)


def from_dict(doc: dict, *, expect=None, **options):
    """The scene described by the plain data ``doc`` (as :func:`to_dict` gives), built by
    replaying its constructor and builder calls (see :func:`load`)."""
    cls = _scene_class(doc, expect)
    arguments = doc["scene"]
    if not isinstance(arguments, dict):
        raise ValueError(f"scene must be a table of constructor arguments, got {_SHORT.repr(arguments)}")
    init = inspect.signature(cls.__init__)
    _check_arguments(init, options, "options")
    merged = {**arguments, **options}
    _check_arguments(init, merged, "[scene]")
    try:
        scene = cls(**merged)
    except (ValueError, TypeError) as e:
        raise ValueError(f"[scene]: {e}") from None
    build = doc.get("build", [])
    if not isinstance(build, list):
        raise ValueError(f"build must be an array of tables ([[build]]), got {_SHORT.repr(build)}")
    methods = builder_methods(cls)
    for i, entry in enumerate(build):
        _replay(scene, methods, entry, f"[[build]] entry {i + 1}")
    return scene


def _scene_class(doc, expect):
    """The scene class of the document's ``kind``, after checking its top-level keys."""
    if not isinstance(doc, dict):
        raise ValueError(f"a scene file must be a table, got {_SHORT.repr(doc)}")
    for key in doc:
        if key not in TOP_KEYS:
            raise ValueError(f"unknown top-level key {key!r} (= {_SHORT.repr(doc[key])}); "
                             f"expected {', '.join(TOP_KEYS)}")
    for key in ("kind", "scene"):
        if key not in doc:
            raise ValueError(f"missing required top-level key {key!r}")
    version = doc.get("version", VERSION)
    if isinstance(version, bool) or version != VERSION:
        raise ValueError(f"version must be {VERSION}, got {version!r}")
    kinds = _kinds()
    kind = doc["kind"]
    if not isinstance(kind, str) or kind not in kinds:
        raise ValueError(f"kind must be one of {sorted(kinds)}, got {kind!r}")
    cls = kinds[kind]
    if expect is not None and not issubclass(cls, expect):
        raise ValueError(f"kind = {kind!r} describes a {cls.__name__}, not a {expect.__name__} "
                         f"(floe.scenefile.load reads either)")
    return cls


def _replay(scene, methods: dict, entry, where: str) -> None:
    """Calls the builder method of one ``[[build]]`` entry on ``scene``."""
    if not isinstance(entry, dict):
        raise ValueError(f"{where} must be a table, got {_SHORT.repr(entry)}")
    if "call" not in entry:
        raise ValueError(f"{where}: missing required key 'call' (the builder method's name)")
    name = entry["call"]
    if not isinstance(name, str) or name not in methods:
        raise ValueError(f"{where}: call = {name!r} is not a builder method of "
                         f"{type(scene).__name__} (one of {', '.join(sorted(methods))})")
    where = f"{where} ({name})"
    arguments = {k: v for k, v in entry.items() if k != "call"}
    _check_arguments(methods[name], arguments, where)
    try:
        getattr(scene, name)(**{k: _surface_or_value(v) for k, v in arguments.items()})
    except (ValueError, TypeError) as e:
        raise ValueError(f"{where}: {e}") from None


def _check_arguments(signature: inspect.Signature, arguments: dict, where: str) -> None:
    """ValueError naming `where` and the key for an unknown or missing argument, or for a value
    whose default is a bool or a string and that is not one."""
    params = {k: p for k, p in signature.parameters.items() if k != "self"}
    for key, value in arguments.items():
        if key not in params:
            raise ValueError(f"{where}: unknown key {key!r} (= {_SHORT.repr(value)}); "
                             f"expected one of {', '.join(params)}")
        default = params[key].default
        if isinstance(default, bool) and not isinstance(value, bool):
            raise ValueError(f"{where}: {key} must be true or false, got {_SHORT.repr(value)}")
        if isinstance(default, str) and not isinstance(value, str):
            raise ValueError(f"{where}: {key} must be a string, got {_SHORT.repr(value)}")
    for key, p in params.items():
        if p.default is inspect.Parameter.empty and key not in arguments and where != "options":
            raise ValueError(f"{where}: missing required key {key!r}")


def _surface_or_value(value):
    """A table of exactly ``points`` and ``faces`` as a pyvista surface; anything else as is."""
    if not (isinstance(value, dict) and set(value) == SURFACE_KEYS):
        return value
    import pyvista as pv

    try:
        points = np.asarray(value["points"], dtype=float)
        faces = np.asarray(value["faces"], dtype=np.int64)
    except (TypeError, ValueError):
        raise ValueError(f"a surface needs points (n, 3) and integer faces, "
                         f"got {_SHORT.repr(value)}") from None
    if points.ndim != 2 or points.shape[1] != 3 or faces.ndim != 1:
        raise ValueError(f"a surface needs points of shape (n, 3) and a flat faces list, got points "
                         f"of shape {points.shape} and faces of shape {faces.shape}")
    return pv.PolyData(points, faces)
