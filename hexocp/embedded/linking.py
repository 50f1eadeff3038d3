"""Shared sub-functions across generated files: CasADi ``external`` stubs and the :class:`Linker`.

``solvers/`` holds one C file per function (:mod:`.codegen`). A sub-function that several files
call (the domain, the attitude OCP, a scheme's plan and finish halves, ...) is generated once, in
its own file, and the other files call it by its C name. CasADi's CodeGenerator emits such a call
for an ``External`` function: a declaration ``int name(arg, res, iw, w, mem);`` and the call,
resolved when the files are linked (casadi issue #1402). An ``External`` is loaded from a shared
library; what the generator needs of it is its signature: the number, names and (dense)
sparsities of its inputs and outputs, and its work sizes (the caller's work vector includes the
callee's). :func:`stub_source` writes those as a small C file, :func:`external` compiles it (about
0.1 s) and loads it with ``casadi.external``. The stub's evaluation returns an error: it is never
evaluated. The reference Functions (the ones Python evaluates) never contain a stub.

A :class:`Linker` maps the names of the shared sub-functions to their C names. The builders of
the controller call ``link(f)`` at every point where they compose a shared sub-function; the
reference builders pass the identity, the generator a Linker, which returns the stub and records
``f`` (renamed to its C name) as a generated file of its own. Its work sizes are those of that
same Function, so the caller's work vector is large enough (tested against the compiled C).
"""

from __future__ import annotations

import hashlib
import tempfile
from collections.abc import Mapping
from pathlib import Path

import casadi as ca

from ..exceptions import CodegenError


def _c_list(values) -> str:
    return ", ".join(str(int(v)) for v in values)


def stub_source(f: ca.Function, name: str) -> str:
    """C text of the signature stub of ``f`` under the C name ``name`` (CasADi's ``casadi_int`` is
    ``long long`` in the Python library that loads it)."""
    ll = "long long"
    lines = ["/* signature stub for casadi.external (hexocp.embedded.linking): never evaluated */"]
    for kind, count, names, sparsity in (
        ("in", f.n_in(), f.name_in, f.sparsity_in),
        ("out", f.n_out(), f.name_out, f.sparsity_out),
    ):
        for i in range(count):
            sp = sparsity(i)
            if not sp.is_dense():
                raise CodegenError(f"{name}: {kind}put {i} of {f.name()} is not dense; the stubs take dense ports")
            lines.append(f"static const {ll} sp_{kind}{i}[] = {{{_c_list(sp.compress())}}};")
        lines.append(f"static const {ll}* sp_{kind}[] = {{{', '.join(f'sp_{kind}{i}' for i in range(count))}}};")
        quoted = ", ".join(f'"{names(i)}"' for i in range(count))
        lines.append(f"static const char* names_{kind}[] = {{{quoted}}};")
        lines.append(f"{ll} {name}_n_{kind}(void) {{ return {count}; }}")
        lines.append(
            f"const char* {name}_name_{kind}({ll} i) {{ return i >= 0 && i < {count} ? names_{kind}[i] : 0; }}"
        )
        lines.append(
            f"const {ll}* {name}_sparsity_{kind}({ll} i) {{ return i >= 0 && i < {count} ? sp_{kind}[i] : 0; }}"
        )
    lines.append(
        f"int {name}_work({ll}* sz_arg, {ll}* sz_res, {ll}* sz_iw, {ll}* sz_w) {{\n"
        f"  *sz_arg = {f.sz_arg()}; *sz_res = {f.sz_res()}; *sz_iw = {f.sz_iw()}; *sz_w = {f.sz_w()};\n"
        "  return 0;\n}"
    )
    lines.append(
        f"int {name}(const double** arg, double** res, {ll}* iw, double* w, int mem) {{\n"
        "  (void) arg; (void) res; (void) iw; (void) w; (void) mem;\n  return 1;\n}"
    )
    return "\n".join(lines) + "\n"


def external(f: ca.Function, name: str, directory) -> ca.Function:
    """``casadi.external`` of the signature stub of ``f`` named ``name``, compiled in ``directory``."""
    from .build import require_compiler, run_compiler

    text = stub_source(f, name)
    stem = f"stub_{name}_{hashlib.sha256(text.encode()).hexdigest()[:12]}"
    directory = Path(directory)
    src, lib = directory / f"{stem}.c", directory / f"{stem}.so"
    if not lib.is_file():
        src.write_text(text)
        run_compiler([*require_compiler(), "-shared", "-fPIC", "-O0", str(src), "-o", str(lib)])
    ext = ca.external(name, str(lib.resolve()))
    for what, a, b in (("sz_w", ext.sz_w(), f.sz_w()), ("sz_iw", ext.sz_iw(), f.sz_iw())):
        if a != b:  # pragma: no cover - the stub is written from f
            raise CodegenError(f"{name}: the stub's {what} is {a}, the Function's {b}")
    return ext


def renamed(f: ca.Function, name: str) -> ca.Function:
    """``f`` under another name: a Function of the same kind (SX or MX) that calls or inlines it."""
    if f.name() == name:
        return f
    sym = ca.SX if f.is_a("SXFunction") else ca.MX
    args = [sym.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
    names_in = [f.name_in(i) for i in range(f.n_in())]
    names_out = [f.name_out(i) for i in range(f.n_out())]
    return ca.Function(name, args, f.call(args), names_in, names_out)


class Linker:
    """``link(f)``: the stub of a shared sub-function, and the record of its own generated file.

    Args:
        shared: ``{name of the sub-function: its C name}``; any other Function is returned as it is.
        directory: where the stubs are compiled (a temporary directory by default).
        units: Functions to generate under a C name instead of the one passed to ``link`` (for
            example the registry's ``hexocp_domain`` for the controller's ``domain``: same ports).

    Attributes:
        units: ``{C name: Function}`` of the shared sub-functions linked so far, in link order.
        memo: a dict in which builders keep what they built with this linker (so that two
            registry entries share one build).
    """

    def __init__(self, shared: Mapping[str, str], directory=None, units: Mapping[str, ca.Function] | None = None):
        self.shared = dict(shared)
        self._given = dict(units or {})
        self.units: dict[str, ca.Function] = {}
        self.memo: dict = {}  # builders keep the Functions they built with this linker here
        self._stubs: dict[str, ca.Function] = {}
        self._sources: dict[str, ca.Function] = {}
        self._tmp = None
        if directory is None:
            self._tmp = tempfile.TemporaryDirectory(prefix="hexocp-stubs-")
            directory = self._tmp.name
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)

    def __enter__(self) -> Linker:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __call__(self, f: ca.Function) -> ca.Function:
        name = self.shared.get(f.name())
        if name is None:
            return f
        if name not in self._stubs:
            unit = self._given.get(name) or renamed(f, name)
            self.units[name] = unit
            self._sources[name] = f
            self._stubs[name] = external(unit, name, self.directory)
        elif f is not self._sources[name] and name not in self._given:
            # a second Function under a shared name (another scheme's copy): it must be the same one
            if f.serialize() != self._sources[name].serialize():
                raise CodegenError(
                    f"two different Functions named {f.name()!r} would be generated as {name}: "
                    "give them different names (or map them to different files in SHARED)"
                )
        return self._stubs[name]

    def close(self) -> None:
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None


def identity(f: ca.Function) -> ca.Function:
    """The link of the reference Functions: every sub-function is called as it is."""
    return f


__all__ = ["Linker", "external", "identity", "renamed", "stub_source"]
