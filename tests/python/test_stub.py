"""The hand-written stub (native/python/uos.pyi) against the module it describes: every public
function and class of the module is in the stub and the other way round, every function's
parameters have the same names, order, keyword-only split and defaults as the runtime
signature pybind11 reports, and every class's attributes and methods are the runtime's."""
import ast
import re
from pathlib import Path

import pytest

STUB = Path(__file__).resolve().parents[2] / "native" / "python" / "uos.pyi"


def split_top_level(text):
    """Split at commas outside brackets and quotes."""
    parts, depth, quote, cur = [], 0, None, ""
    for ch in text:
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append(cur.strip())
            cur = ""
            continue
        cur += ch
    if cur.strip():
        parts.append(cur.strip())
    return parts


class _Missing:
    def __repr__(self):
        return "-"


MISSING = _Missing()


def literal(text):
    try:
        value = ast.literal_eval(text)
        return tuple(value) if isinstance(value, list) else value  # pybind11 prints sequences as lists
    except (ValueError, SyntaxError):
        return MISSING  # a default pybind11 prints as a repr: only its presence is compared


def runtime_signatures(obj, name):
    """[(params, kw_only_from)] for each overload of a pybind11 function: params as
    (name, has_default, default) from the signature lines of its docstring."""
    doc = obj.__doc__ or ""
    lines = [l.strip() for l in doc.splitlines()]
    sigs = []
    for line in lines:
        m = re.match(r"^(?:\d+\. )?" + re.escape(name) + r"\((.*)\) -> .*$", line)
        if not m:
            continue
        params, kw_from = [], None
        for part in split_top_level(m.group(1)):
            if part == "*":
                kw_from = len(params)
                continue
            pname, _, rest = part.partition(":")
            default = MISSING
            has_default = False
            if " = " in rest:
                has_default = True
                default = literal(rest.split(" = ", 1)[1].strip())
            params.append((pname.strip(), has_default, default))
        sigs.append((params, kw_from))
    return sigs


def stub_signature(fn, method=False):
    a = fn.args
    positional = a.posonlyargs + a.args
    if method:
        positional = positional[1:]  # self
    defaults = [None] * (len(positional) - len(a.defaults)) + list(a.defaults)
    params = []
    for arg, d in zip(positional, defaults):
        params.append((arg.arg, d is not None, literal(ast.unparse(d)) if d is not None else MISSING))
    kw_from = len(params) if a.kwonlyargs else None
    for arg, d in zip(a.kwonlyargs, a.kw_defaults):
        params.append((arg.arg, d is not None, literal(ast.unparse(d)) if d is not None else MISSING))
    return params, kw_from


def same(stub_params, rt_params):
    if [p[:2] for p in stub_params] != [p[:2] for p in rt_params]:
        return False
    for (_, _, a), (_, _, b) in zip(stub_params, rt_params):
        if a is not MISSING and b is not MISSING and a != b:
            return False
    return True


@pytest.fixture(scope="module")
def stub():
    tree = ast.parse(STUB.read_text())
    functions = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    names = {t.id for n in tree.body if isinstance(n, ast.AnnAssign) for t in [n.target]}
    names |= {t.id for n in tree.body if isinstance(n, ast.Assign) for t in n.targets if isinstance(t, ast.Name)}
    return functions, classes, names


def public(uos):
    return {n: getattr(uos, n) for n in dir(uos) if not n.startswith("_")}


def test_every_runtime_name_is_in_the_stub(uos, stub):
    functions, classes, names = stub
    missing = [n for n in public(uos) if n not in functions and n not in classes and n not in names]
    assert not missing, "in the module, not in uos.pyi: %s" % missing


def test_every_stub_name_is_in_the_module(uos, stub):
    functions, classes, _ = stub
    runtime = public(uos)
    extra = [n for n in list(functions) + list(classes) if n not in runtime]
    assert not extra, "in uos.pyi, not in the module: %s" % extra


def test_function_signatures_match(uos, stub):
    functions, _, _ = stub
    wrong = []
    for name, fn in functions.items():
        sigs = runtime_signatures(getattr(uos, name), name)
        assert sigs, "no signature in %s's docstring" % name
        params, kw_from = stub_signature(fn)
        if not any(same(params, p) and kw_from == k for p, k in sigs):
            wrong.append("%s: stub %s (keyword-only from %s), module %s" % (name, params, kw_from, sigs))
    assert not wrong, "\n".join(wrong)


def test_classes_match(uos, stub):
    _, classes, _ = stub
    wrong = []
    for name, cls in classes.items():
        rt = getattr(uos, name)
        if issubclass(rt, BaseException):
            continue
        rt_attrs = {n for n in dir(rt) if not n.startswith("_")}
        stub_attrs = {n.target.id for n in cls.body if isinstance(n, ast.AnnAssign)}
        methods = {n.name: n for n in cls.body if isinstance(n, ast.FunctionDef)}
        stub_public = stub_attrs | {m for m in methods if not m.startswith("_")}
        if rt_attrs != stub_public:
            wrong.append("%s: only in the module %s, only in the stub %s"
                         % (name, sorted(rt_attrs - stub_public), sorted(stub_public - rt_attrs)))
        for mname, fn in methods.items():
            sigs = runtime_signatures(getattr(rt, mname), mname)
            params, kw_from = stub_signature(fn, method=True)
            # pybind11 lists self first
            sigs = [([p for p in ps if p[0] != "self"], None if k is None else k - 1) for ps, k in sigs]
            if not any(same(params, p) and kw_from == k for p, k in sigs):
                wrong.append("%s.%s: stub %s, module %s" % (name, mname, [p[0] for p in params], sigs))
    assert not wrong, "\n".join(wrong)


def test_the_checks_catch_drift():
    """The comparison is not vacuous: a parameter dropped or a default changed is caught."""
    rt = [("a", False, MISSING), ("b", True, 2.0)]
    assert same([("a", False, MISSING), ("b", True, 2.0)], rt)
    assert not same([("a", False, MISSING)], rt)
    assert not same([("a", False, MISSING), ("b", True, 3.0)], rt)
    assert not same([("a", False, MISSING), ("c", True, 2.0)], rt)
    doc = "f(x: numpy.ndarray[numpy.float64[m, 3]], *, s: str = 'auto', p: object = None) -> None\n\nDoc."
    class F:
        __doc__ = doc
    assert runtime_signatures(F, "f") == [([("x", False, MISSING), ("s", True, "auto"), ("p", True, None)], 1)]
