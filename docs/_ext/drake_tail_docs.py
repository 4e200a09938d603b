"""Sphinx extension: the pages of the drake-tail site that are generated at build time.

Before Sphinx reads the sources it writes, into ``docs/_generated/`` (not committed):

* ``api/<layer>.rst``: one page per layer (model, symbolic, drake, io, analysis, viz, apps, cli)
  with an ``automodule`` for the layer package and for every module below it, found by walking
  the installed package with :mod:`pkgutil` (a module or subpackage added to a layer appears
  without editing the docs; autodoc then documents every name of its ``__all__``);
* ``tutorials/<notebook>.ipynb``: the notebooks of ``notebooks/`` (executed in that folder, so
  the files they write, e.g. a replay shown in an iframe, are copied into the site). A notebook
  that the tests already executed (``DRAKE_TAIL_EXECUTED_NOTEBOOKS``, a folder of executed
  copies written by ``tests/test_notebooks.py``) is used with its outputs when its code cells
  equal the committed ones; any other notebook is executed by myst-nb during the build (short runs,
  ``DRAKE_TAIL_NOTEBOOK_SHORT=1``);
* ``gallery/``: ``drake-tail reproduce`` run into ``gallery/results/``, and the page showing its
  figures.

A file is rewritten only when its text changes, so an incremental build re-reads only what moved.
"""

import importlib
import inspect
import json
import os
import pkgutil
import re
import reprlib
import shutil
from pathlib import Path

from docutils import nodes
from sphinx.pycode import ModuleAnalyzer
from sphinx.util import logging

logger = logging.getLogger(__name__)

LAYERS = ("model", "symbolic", "drake", "io", "analysis", "viz", "apps", "cli")
LAYER_TITLES = {
    "model": "model: numpy physics",
    "symbolic": "symbolic: pydrake.symbolic derivations",
    "drake": "drake: plants, systems, simulations",
    "io": "io: files, tables, scenarios, robot files",
    "analysis": "analysis: studies",
    "viz": "viz: figures and replays",
    "apps": "apps: one job per command",
    "cli": "cli: the command line's modules",
}
EXECUTED_SWITCH = "DRAKE_TAIL_EXECUTED_NOTEBOOKS"


def _write(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` unless it already holds exactly that."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


def layer_modules(layer: str) -> list:
    """The public modules of ``drake_tail.<layer>``, the package first, then every module and
    subpackage below it in name order (names starting with ``_`` and ``__main__`` left out)."""
    package = importlib.import_module(f"drake_tail.{layer}")
    names = [package.__name__]
    for info in pkgutil.walk_packages(package.__path__, prefix=package.__name__ + "."):
        if any(part.startswith("_") for part in info.name.split(".")):
            continue
        names.append(info.name)
    return sorted(set(names), key=lambda name: (name != package.__name__, name))


def _heading(text: str, char: str) -> str:
    return f"{text}\n{char * len(text)}\n"


def _module_directives(name: str) -> list:
    """reST for one module: ``automodule`` for its classes and functions; ``autodata`` for the
    constants of its ``__all__`` (autodoc documents module data only when it has a doc comment,
    and every name of ``__all__`` is listed); a name re-exported from another module is a short
    entry pointing at the documented original (documenting it twice would make every reference
    to it ambiguous)."""
    module = importlib.import_module(name)
    commented = {attr for (scope, attr) in ModuleAnalyzer.for_module(name).find_attr_docs()
                 if scope == ""}
    data, reexports = [], []
    for member in getattr(module, "__all__", ()):
        obj = getattr(module, member)
        if inspect.ismodule(obj):
            reexports.append((member, obj.__name__, "mod"))
        elif inspect.isclass(obj) or inspect.isroutine(obj):
            home = getattr(obj, "__module__", name)
            if home != name:
                role = "exc" if isinstance(obj, type) and issubclass(obj, BaseException) else (
                    "class" if inspect.isclass(obj) else "func")
                reexports.append((member, f"{home}.{obj.__qualname__}", role))
        elif member not in commented:  # a constant without a doc comment
            data.append(member)
    lines = [f".. automodule:: {name}"]
    skipped = data + [member for member, _, _ in reexports]
    if skipped:
        lines.append(f"   :exclude-members: {', '.join(skipped)}")
    lines.append("")
    for member in data:
        value = " ".join(_SHORT.repr(getattr(module, member)).split())
        lines += [f".. py:data:: {member}", f"   :module: {name}", f"   :value: {value}", ""]
    for member, target, role in reexports:
        lines += [f".. py:data:: {member}", f"   :module: {name}", "",
                  f"   The same object as :{role}:`{target}` (re-exported here).", ""]
    return lines


def _api_pages(out: Path) -> None:
    index = [_heading("API reference", "="), "",
             "One page per layer; imports flow one way, down this list. Every name of every "
             "module's ``__all__`` is documented, generated from the docstrings.", "",
             ".. toctree::", "   :maxdepth: 1", "", "   facade"]
    facade = [_heading("drake_tail: the facade", "="), "",
              ".. automodule:: drake_tail", "   :no-members:", "",
              "The facade's names, each documented in its layer:", ""]
    facade += _module_directives("drake_tail")[3:]
    _write(out / "facade.rst", "\n".join(facade))
    for layer in LAYERS:
        index.append(f"   {layer}")
        modules = layer_modules(layer)
        package = importlib.import_module(modules[0])
        head = (_module_directives(modules[0]) if hasattr(package, "__all__")
                else [f".. automodule:: {modules[0]}", "   :no-members:", ""])
        lines = [_heading(LAYER_TITLES[layer], "="), "", *head]
        for name in modules[1:]:
            lines += [_heading(name, "-"), *_module_directives(name)]
        _write(out / f"{layer}.rst", "\n".join(lines))
    _write(out / "index.rst", "\n".join(index) + "\n")


def _code_sources(nb) -> list:
    return ["".join(cell["source"]) for cell in nb["cells"] if cell["cell_type"] == "code"]


def _tutorials(notebooks: Path, out: Path) -> list:
    """Copy the notebooks into ``out``; return the names of those that myst-nb must execute."""
    executed_dir = os.environ.get(EXECUTED_SWITCH)
    to_execute = []
    for path in sorted(notebooks.glob("*.ipynb")):
        nb = json.loads(path.read_text())
        executed = Path(executed_dir, path.name) if executed_dir else None
        if executed is not None and executed.is_file():
            done = json.loads(executed.read_text())
            if _code_sources(done) == _code_sources(nb):
                nb = done
                nb["metadata"]["mystnb"] = {"execution_mode": "off"}
                written = executed.with_suffix("")  # the files the notebook wrote (a replay)
                if written.is_dir():
                    shutil.copytree(written, out, dirs_exist_ok=True)
        if nb["metadata"].get("mystnb", {}).get("execution_mode") != "off":
            to_execute.append(path.name)
        nb["metadata"].pop("widgets", None)  # widget state needs a widget manager from a CDN
        _write(out / path.name, json.dumps(nb, indent=1) + "\n")
    return to_execute


def _gallery(out: Path) -> None:
    """Run ``reproduce`` into ``out/results`` and write the gallery page."""
    from drake_tail.apps.reproduce import REPLAY, reproduce

    results = out / "results"
    summary = reproduce(results, quiet=True)
    figures = [("figure3.png", "Fig. 3 reproduced: the 10 deg body-angle maneuver in 0.2 s with a "
                "tail (black) and a reaction wheel (red) of equal moment of inertia hinged at the "
                "body's edge: body angle, hinge angle, hinge torque and motor speed."),
               ("figure4.png", "Fig. 4 reproduced: the same maneuver with the hinge at the "
                "body's CoM (r = 0) and at its edge (r = 0.4 m), for the tail (top row) and the "
                "wheel (bottom row)."),
               ("table1.png", "Table I reproduced: the cheetah's body pitch during the flight "
                "phases of its gallop.")]
    lines = ["# Gallery", "",
             "The figures `drake-tail reproduce` makes, generated when this site was built "
             "(never committed images that could go stale). `drake-tail reproduce --out "
             "results` writes the same files.", ""]
    extra = sorted(p.name for p in results.glob("*.png") if p.name not in dict(figures))
    figures += [(name, name) for name in extra]
    for name, caption in figures:
        if (results / name).exists():
            lines += [f"```{{figure}} results/{name}", f":alt: {name}", "", caption, "```", ""]
    if summary.get("replay"):
        lines += [f"The Meshcat replay of the tail and the wheel side by side "
                  f"({{download}}`{REPLAY} <results/{REPLAY}>`) plays offline in a browser.", ""]
    _write(out / "index.md", "\n".join(lines))


def _mathjax(out: Path) -> None:
    """A local copy of MathJax 2 (the jupyter-server-mathjax package), served from _static."""
    import jupyter_server_mathjax

    source = Path(jupyter_server_mathjax.__file__).parent / "static"
    target = out / "mathjax"
    if not (target / "MathJax.js").exists():
        shutil.copytree(source, target, dirs_exist_ok=True)


def generate(app) -> None:
    srcdir = Path(app.srcdir)
    generated = srcdir / "_generated"
    _api_pages(generated / "api")
    to_execute = _tutorials(srcdir.parent / "notebooks", generated / "tutorials")
    logger.info("drake-tail docs: notebooks executed by this build: %s; with the tests' "
                "outputs: the others", ", ".join(to_execute) or "none")
    _gallery(generated / "gallery")


def _resolve_like_python(app, env, node, contnode):
    """A Python reference that Sphinx cannot find is resolved the way Python resolves the name
    in the module it is written in: ``:func:`size_appendage``` in a module that imports it
    links to where ``size_appendage`` is documented (its defining module); a facade name
    (``drake_tail.simulate``) links to its layer. Anything else stays unresolved (and warns)."""
    if node.get("refdomain") != "py":
        return None
    target = node["reftarget"].lstrip(".~")
    module_name = node.get("py:module") or ""
    class_name = node.get("py:class")
    parts = target.split(".")
    scopes = []
    try:
        module = importlib.import_module(module_name) if module_name else None
    except ImportError:
        module = None
    if module is not None and class_name:
        owner = getattr(module, class_name.split(".")[0], None)
        if owner is not None:
            scopes.append(owner)
    if module is not None:
        scopes.append(module)
    for split in range(len(parts) - 1, 0, -1):  # an absolute dotted path: module + attributes
        try:
            scopes.append((importlib.import_module(".".join(parts[:split])), split))
        except ImportError:
            continue
        break
    domain = env.get_domain("py")
    for scope in scopes:
        first = 0
        if isinstance(scope, tuple):
            scope, first = scope
        obj = _unlazy(getattr(scope, parts[first], None))
        if obj is None:
            continue
        rest = parts[first + 1:]
        if inspect.isclass(obj) or inspect.isroutine(obj):
            home = f"{obj.__module__}.{obj.__qualname__}"
        else:  # a constant: the documented module whose __all__ holds this very object
            homes = [name for name in domain.objects if name.endswith("." + parts[first])
                     and _same_object(name, obj)]
            if len(homes) != 1:
                continue
            home = homes[0]
        canonical = ".".join([home, *rest])
        if canonical == node["reftarget"]:
            continue
        found = domain.resolve_xref(env, node["refdoc"], app.builder, node["reftype"],
                                    canonical, node, contnode)
        if found is not None:
            return found
    return None


def _unlazy(obj):
    """The object behind a :func:`drake_tail.cli.lazy.lazy` stand-in (the command line names
    the library's classes and functions lazily); anything else as it is."""
    return obj._resolve() if type(obj).__name__ == "_Lazy" else obj


def _resolve_lazy_annotations(app, obj, bound_method) -> None:
    """Signatures annotated with a lazy stand-in show (and link) the real class."""
    annotations = getattr(obj, "__annotations__", None)
    if not isinstance(annotations, dict):
        return
    namespace = None
    for key, value in list(annotations.items()):
        if type(value).__name__ == "_Lazy":
            annotations[key] = _unlazy(value)
        elif isinstance(value, str):  # "TemplateParams | None" with TemplateParams lazy
            if namespace is None:
                namespace = {name: _unlazy(item)
                             for name, item in getattr(obj, "__globals__", {}).items()}
            if any(type(item).__name__ == "_Lazy"
                   for item in getattr(obj, "__globals__", {}).values()):
                try:
                    annotations[key] = eval(value, namespace)  # noqa: S307 (our own source)
                except Exception:  # left to autodoc as it is
                    pass


def _same_object(dotted: str, obj) -> bool:
    module_name, _, attr = dotted.rpartition(".")
    try:
        return getattr(importlib.import_module(module_name), attr, None) is obj
    except ImportError:
        return False


_SHORT = reprlib.Repr()
_SHORT.maxstring = _SHORT.maxother = 70
_SUBSTITUTION = re.compile(r"(?<![\\\w`])\|(?=\S)([^|`]*?\S)\|(?![\w`])")
_LITERAL = re.compile(r"(``.+?``)")


def _escape_bars(app, what, name, obj, options, lines) -> None:
    """The docstrings write absolute values as plain text, ``|x|``; in reST that is a
    substitution reference. Escape such bars outside inline literals."""
    for i, line in enumerate(lines):
        if "|" not in line or line.lstrip().startswith(("| ", "+-", "+=")):
            continue
        pieces = _LITERAL.split(line)
        lines[i] = "".join(piece if piece.startswith("``") else
                           _SUBSTITUTION.sub(r"\\|\1\\|", piece) for piece in pieces)


def _prose_napoleon() -> None:
    """The package's attribute docstrings and Returns sections are prose that may hold a colon
    ("M22 = I1 + mu l^2 + Jr [kg m^2]: ..."); napoleon would read the text before the colon as
    a type. Take a type only when it looks like one (no spaces outside brackets)."""
    from sphinx.ext.napoleon import docstring

    def looks_like_type(text: str) -> bool:
        depth, plain = 0, []
        for char in text:
            depth += char in "[("
            depth -= char in "])"
            if depth == 0:
                plain.append(char)
        return " " not in "".join(plain).replace(" | ", "|").replace(", ", ",").strip()

    def parse_attribute(self):
        lines = self._dedent(self._consume_to_end())
        return self._format_field("", "", self.__class__(lines, self._config).lines())

    consume_returns = docstring.GoogleDocstring._consume_returns_section

    def returns(self, preprocess_types=False):
        fields = consume_returns(self, preprocess_types)
        fixed = []
        for name, type_, desc in fields:
            if type_ and not looks_like_type(type_):
                desc = [f"{type_}: {desc[0]}" if desc else type_, *desc[1:]]
                type_ = ""
            fixed.append((name, type_, desc))
        return fixed

    docstring.GoogleDocstring._parse_attribute_docstring = parse_attribute
    docstring.GoogleDocstring._consume_returns_section = returns


def _plain_argparse_help() -> None:
    """sphinx-argparse parses each help string as reST; the help strings are the plain text
    ``--help`` prints (``|x|``, ``*``, ``name_``), so show them as that text."""
    import sphinxarg.ext

    def render_list(items, markdown_help, settings=None):
        children = []
        for item in items:
            if isinstance(item, str):
                for block in item.split("\n\n"):
                    if block.strip():
                        children.append(nodes.paragraph(block, " ".join(block.split())))
            elif isinstance(item, nodes.definition):
                children += item
        return children

    sphinxarg.ext.render_list = render_list


def _copy_written_files(app, exception) -> None:
    """The files the notebooks wrote beside themselves (a replay their output shows in an
    iframe) go to the site beside the notebook's page."""
    if exception is not None or app.builder.format != "html":
        return
    source = Path(app.srcdir) / "_generated" / "tutorials"
    target = Path(app.outdir) / "_generated" / "tutorials"
    for path in source.glob("*"):
        if path.is_file() and path.suffix != ".ipynb":
            target.mkdir(parents=True, exist_ok=True)
            shutil.copy2(path, target / path.name)


def _static(app, config) -> None:
    """Before the HTML builder looks at ``html_static_path``: the local MathJax."""
    _mathjax(Path(app.srcdir) / "_generated" / "static")


def setup(app):
    _prose_napoleon()
    app.connect("config-inited", _static)
    app.connect("build-finished", _copy_written_files)
    _plain_argparse_help()
    app.connect("builder-inited", generate)
    app.connect("autodoc-process-docstring", _escape_bars, priority=400)
    app.connect("missing-reference", _resolve_like_python)
    app.connect("autodoc-before-process-signature", _resolve_lazy_annotations)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
