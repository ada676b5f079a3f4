"""The only module that calls fmpy: one FMI 2.0 Co-Simulation instance with names, not numbers.

An :class:`FMU` extracts its archive once, looks every value reference up by name once,
instantiates with a logger that keeps the FMU's messages (and forwards them to a sink,
e.g. ``fmu.log``), and turns every failing FMI call into an :class:`FMUError` that
carries the function, the status and what the FMU said.
"""

from __future__ import annotations

import atexit
import ctypes
import functools
import shutil
import weakref
from collections.abc import Callable, Iterable, Sequence
from ctypes import byref
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    defaultCallbacks,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

STATUS = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"]


class FMUError(RuntimeError):
    """An FMI call failed. ``messages`` holds what the FMU logged during that call."""

    def __init__(self, instance: str, function: str, status: int, messages: list[str]):
        said = "; ".join(messages) if messages else "no message from the FMU"
        label = STATUS[status] if 0 <= status < len(STATUS) else str(status)
        super().__init__(f"{instance}: {function} returned {label}: {said}")
        self.instance, self.function, self.status, self.messages = (
            instance, function, status, messages)


# fmpy's logger proxy (it formats the variadic message) is one per process: every FMU's
# messages reach the last callback registered. So there is one callback, and it hands each
# message to the FMU object of its instance name (names are unique among live instances).
_INSTANCES: dict[str, weakref.ref[FMU]] = {}


def _dispatch(env: Any, instance: bytes, status: int, category: bytes, message: bytes) -> None:
    name = instance.decode(errors="replace") if instance else ""
    ref = _INSTANCES.get(name)
    fmu = ref() if ref is not None else None
    if fmu is not None:
        fmu._on_log(env, instance, status, category, message)


_LOGGER = fmi2CallbackLoggerTYPE(_dispatch)


class UnknownVariableError(KeyError):
    """A variable name that the FMU does not have."""


@dataclass(frozen=True)
class LogRecord:
    """One message of the FMU logger."""

    instance: str
    status: str
    category: str
    message: str


@dataclass(frozen=True)
class _Var:
    vr: int
    type: str
    causality: str


class Channel:
    """A fixed list of variables of one type, resolved once, for the hot loop.

    The value-reference array and the value buffer are allocated once and the FMI function
    is called directly (fmpy loaded it; its per-call wrapper would rebuild both arrays):
    about 2 us per call instead of 13. A failing status raises FMUError as everywhere."""

    _CTYPES = {"Real": ctypes.c_double, "Integer": ctypes.c_int, "Boolean": ctypes.c_int}

    def __init__(self, fmu: FMU, names: Sequence[str]):
        vars_ = [fmu.variable(n) for n in names]
        types = {v.type for v in vars_}
        if len(types) > 1:
            raise TypeError(f"a Channel holds one type, got {sorted(types)} for {list(names)}")
        self.names = list(names)
        self.type = types.pop() if types else "Real"
        self.vrs = [v.vr for v in vars_]
        self._fmu = fmu
        n = len(self.vrs)
        self._n = n
        self._vr = (ctypes.c_uint * max(n, 1))(*self.vrs)
        self._buf = (self._CTYPES[self.type] * max(n, 1))()
        self._get = fmu._slave._functions[f"fmi2Get{self.type}"]
        self._set = fmu._slave._functions[f"fmi2Set{self.type}"]
        self._get_name, self._set_name = f"fmi2Get{self.type}", f"fmi2Set{self.type}"
        self._bool = self.type == "Boolean"

    def _fail(self, function: str, status: int) -> None:
        raise FMUError(self._fmu.name, function, status, list(self._fmu._pending))

    def get(self) -> list[Any]:
        fmu = self._fmu
        fmu._pending = []
        status = self._get(fmu._slave.component, self._vr, self._n, self._buf)
        if status > 1:
            self._fail(self._get_name, status)
        out = self._buf[: self._n]
        return [bool(v) for v in out] if self._bool else out

    def set(self, values: Sequence[Any]) -> None:
        buf = self._buf
        if self._bool:
            buf[: self._n] = [1 if v else 0 for v in values]
        elif self.type == "Integer":
            buf[: self._n] = [int(v) for v in values]
        else:
            buf[: self._n] = values
        fmu = self._fmu
        fmu._pending = []
        status = self._set(fmu._slave.component, self._vr, self._n, buf)
        if status > 1:
            self._fail(self._set_name, status)


class FMU2SlaveCached(FMU2Slave):  # fmpy picks the FMI version by the class name's prefix
    """fmpy's FMU2Slave with the C prototypes of the FMI functions (argument names and
    types, result type) read once per process: fmpy derives them from its own method
    signatures with inspect for every instance (~1 ms, a third of instantiating both FMUs
    of a run); they do not depend on the library, only each function pointer does."""

    _protos: list[tuple[str, list[str], list[Any], Any]] | None = None

    def _loadFunctions(self) -> None:
        protos = FMU2SlaveCached._protos
        if protos is None:
            super()._loadFunctions()
            FMU2SlaveCached._protos = [(name, list(f.argnames), list(f.argtypes), f.restype)
                              for name, f in self._functions.items()]
            return
        for name, argnames, argtypes, restype in protos:
            c_fun = getattr(self.dll, name)
            c_fun.argnames = argnames
            c_fun.argtypes = argtypes
            c_fun.restype = restype
            self._functions[name] = c_fun


_FREE_DIRS: dict[tuple[str, int], list[str]] = {}  # extracted FMUs no live instance uses


def _take_dir(path: str, mtime_ns: int) -> str:
    """An extracted copy of the FMU file for one live instance: a free one from an earlier
    instance of the same file version, else a new extraction (extracting costs ~7 ms, a
    tenth of a short run). Each live instance has its own copy, so its shared library is
    its own; copies are removed at exit."""
    free = _FREE_DIRS.setdefault((path, mtime_ns), [])
    if free:
        return free.pop()
    folder = extract(path)
    atexit.register(shutil.rmtree, folder, True)
    return folder


def _give_dir(path: str, mtime_ns: int, folder: str) -> None:
    _FREE_DIRS.setdefault((path, mtime_ns), []).append(folder)


@functools.lru_cache(maxsize=16)
def _model_description(path: str, mtime_ns: int) -> Any:
    """modelDescription.xml parsed once per FMU file version (parsing costs ~20 ms)."""
    del mtime_ns  # part of the cache key
    return read_model_description(path)


@functools.lru_cache(maxsize=16)
def _variables(path: str, mtime_ns: int) -> dict[str, _Var]:
    """Name -> (value reference, type, causality), built once per FMU file version (~6 ms
    for NSbSWR.fmu's variables; read-only, shared by the instances)."""
    return {v.name: _Var(v.valueReference, v.type, v.causality)
            for v in _model_description(path, mtime_ns).modelVariables}


def describe(path: Path | str) -> dict[str, Any]:
    """Identity of an FMU file without instantiating it: model, FMI version, GUID (the
    instantiation token of FMI 3.0), variable counts, and the slot groups (FMI 2.0) or the
    array sizes (FMI 3.0)."""
    import re

    md = read_model_description(str(path))
    counts: dict[str, int] = {}
    slots: dict[str, int] = {}  # numbered slot groups (wp, obs, bnd_left, hull...): how many
    arrays: dict[str, int] = {}  # FMI 3.0: the same groups as one array per field
    for v in md.modelVariables:
        counts[v.causality] = counts.get(v.causality, 0) + 1
        m = re.fullmatch(r"(\w+)\[(\d+)\]\.\w+", v.name)
        if m:
            slots[m.group(1)] = max(slots.get(m.group(1), 0), int(m.group(2)) + 1)
        if getattr(v, "dimensions", None):
            arrays[v.name] = int(v.dimensions[0].start)
    out = {"path": str(path), "model": md.modelName, "fmi": md.fmiVersion, "guid": md.guid,
           "variables": len(md.modelVariables), "by_causality": counts}
    return out | ({"arrays": arrays} if arrays else {"slots": slots})


class FMU:
    """An instance of an FMI 2.0 Co-Simulation FMU.

    Parameters
    ----------
    path : Path
        The ``.fmu`` archive.
    instance_name : str
        Name given to ``fmi2Instantiate`` (appears in every log message).
    log_sink : callable, optional
        Called with every :class:`LogRecord` as it arrives.
    debug_logging : bool
        Turn the FMU's event messages on (errors and warnings are always reported).
    """

    def __init__(self, path: Path | str, instance_name: str,
                 log_sink: Callable[[LogRecord], None] | None = None,
                 debug_logging: bool = False):
        self.path = Path(path)
        self.name = instance_name
        self._key = (str(self.path), self.path.stat().st_mtime_ns)
        self.model = _model_description(*self._key)
        self._unzipdir = _take_dir(*self._key)
        self._vars = _variables(*self._key)
        self.records: list[LogRecord] = []
        self._pending: list[str] = []
        self._sink = log_sink
        live = _INSTANCES.get(instance_name)
        if live is not None and live() is not None:
            raise ValueError(f"an FMU instance named {instance_name!r} is already live: "
                             "instance names must be unique (they route the log messages)")
        _INSTANCES[instance_name] = weakref.ref(self)
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = _LOGGER
        self._callbacks.allocateMemory = defaultCallbacks.allocateMemory
        self._callbacks.freeMemory = defaultCallbacks.freeMemory
        from fmpy.logging import addLoggerProxy

        addLoggerProxy(byref(self._callbacks))
        self._slave = FMU2SlaveCached(guid=self.model.guid, unzipDirectory=self._unzipdir,
                                      modelIdentifier=self.model.coSimulation.modelIdentifier,
                                      instanceName=instance_name)
        self._instantiated = False
        self._call("fmi2Instantiate", callbacks=self._callbacks, loggingOn=debug_logging)
        self._instantiated = True
        self._do_step = self._slave._functions["fmi2DoStep"]
        if debug_logging:
            self._call("fmi2SetDebugLogging", True,
                       ["logStatusError", "logStatusWarning", "logEvents", "logRisk"])

    # ---------------------------------------------------------------- plumbing
    def _on_log(self, env: Any, instance: bytes, status: int, category: bytes,
                message: bytes) -> None:
        rec = LogRecord(instance.decode(errors="replace") if instance else self.name,
                        STATUS[status] if 0 <= status < len(STATUS) else str(status),
                        category.decode(errors="replace") if category else "",
                        message.decode(errors="replace") if message else "")
        self.records.append(rec)
        if status >= 1:
            self._pending.append(rec.message)
        if self._sink:
            self._sink(rec)

    _METHODS = {
        "fmi2Instantiate": "instantiate",
        "fmi2SetDebugLogging": "setDebugLogging",
        "fmi2SetupExperiment": "setupExperiment",
        "fmi2EnterInitializationMode": "enterInitializationMode",
        "fmi2ExitInitializationMode": "exitInitializationMode",
        "fmi2DoStep": "doStep",
        "fmi2Terminate": "terminate",
        "fmi2Reset": "reset",
        "fmi2GetReal": "getReal",
        "fmi2GetInteger": "getInteger",
        "fmi2GetBoolean": "getBoolean",
        "fmi2SetReal": "setReal",
        "fmi2SetInteger": "setInteger",
        "fmi2SetBoolean": "setBoolean",
        "fmi2GetFMUstate": "getFMUState",
        "fmi2SetFMUstate": "setFMUState",
        "fmi2FreeFMUstate": "freeFMUState",
    }

    def _call(self, function: str, *args: Any, **kwargs: Any) -> Any:
        """The one choke point: every FMI call goes through here."""
        self._pending = []
        try:
            out = getattr(self._slave, self._METHODS[function])(*args, **kwargs)
        except FMICallException as exc:
            raise FMUError(self.name, function, exc.status, list(self._pending)) from None
        except Exception as exc:  # fmpy raises plain Exceptions for a NULL instance
            if function == "fmi2Instantiate":
                raise FMUError(self.name, function, 3, list(self._pending) or [str(exc)]) from None
            raise
        return out

    # ---------------------------------------------------------------- variables
    def variable(self, name: str) -> _Var:
        try:
            return self._vars[name]
        except KeyError:
            raise UnknownVariableError(f"{self.path.name} has no variable {name!r}") from None

    @property
    def variable_names(self) -> list[str]:
        return list(self._vars)

    def set(self, values: dict[str, Any]) -> None:
        """Set variables by name (grouped by type, one FMI call per type)."""
        by_type: dict[str, tuple[list[int], list[Any]]] = {}
        for name, value in values.items():
            v = self.variable(name)
            vrs, vals = by_type.setdefault(v.type, ([], []))
            vrs.append(v.vr)
            vals.append(bool(value) if v.type == "Boolean" else value)
        for typ, (vrs, vals) in by_type.items():
            self._call(f"fmi2Set{typ}", vrs, vals)

    def get(self, names: Iterable[str]) -> dict[str, Any]:
        """Get variables by name."""
        names = list(names)
        out: dict[str, Any] = {}
        by_type: dict[str, list[str]] = {}
        for n in names:
            by_type.setdefault(self.variable(n).type, []).append(n)
        for typ, ns in by_type.items():
            vals = self._call(f"fmi2Get{typ}", [self._vars[n].vr for n in ns])
            out.update(zip(ns, vals))
        return {n: out[n] for n in names}

    def channel(self, names: Sequence[str]) -> Channel:
        return Channel(self, names)

    # ---------------------------------------------------------------- life cycle
    def initialize(self, start_time: float = 0.0, parameters: dict[str, Any] | None = None,
                   inputs: dict[str, Any] | None = None) -> None:
        """setupExperiment, parameters and inputs, enter and exit initialization mode."""
        self.enter_initialization(start_time, parameters)
        if inputs:
            self.set(inputs)
        self._call("fmi2ExitInitializationMode")

    def enter_initialization(self, start_time: float = 0.0,
                             parameters: dict[str, Any] | None = None) -> None:
        """setupExperiment, parameters, enter initialization mode (inputs may follow)."""
        self._call("fmi2SetupExperiment", startTime=start_time)
        if parameters:
            self.set(parameters)
        self._call("fmi2EnterInitializationMode")

    def exit_initialization(self) -> None:
        """Leave initialization mode (again, after a refused attempt was corrected)."""
        self._call("fmi2ExitInitializationMode")

    def get_state(self) -> Any:
        """A copy of the FMU's whole state (fmi2GetFMUstate); free it with free_state."""
        return self._call("fmi2GetFMUstate")

    def set_state(self, state: Any) -> None:
        self._call("fmi2SetFMUstate", state)

    def free_state(self, state: Any) -> None:
        self._call("fmi2FreeFMUstate", state)

    def do_step(self, t: float, h: float) -> None:
        """fmi2DoStep, called directly (the hot loop)."""
        self._pending = []
        status = self._do_step(self._slave.component, t, h, 1)
        if status > 1:
            raise FMUError(self.name, "fmi2DoStep", status, list(self._pending))

    def reset(self) -> None:
        self._call("fmi2Reset")

    def terminate(self) -> None:
        self._call("fmi2Terminate")

    def close(self) -> None:
        """Free the instance (safe to call twice); its extracted copy goes back to the pool
        for the next instance of the same FMU."""
        ref = _INSTANCES.get(self.name)
        if ref is not None and ref() is self:
            del _INSTANCES[self.name]
        if self._instantiated:
            self._instantiated = False
            try:
                self._slave.freeInstance()
            finally:
                self._slave.freeLibrary()
        if self._unzipdir:
            _give_dir(*self._key, self._unzipdir)
            self._unzipdir = ""

    def __enter__(self) -> FMU:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
