"""Sphinx helpers of the dak documentation, each generating text from the code so that the pages cannot drift.

- ``dak-errors`` lists every message a loader can raise (:class:`~dak.core.exceptions.DataError`,
  :class:`~dak.core.exceptions.UsageError`), read from its source and the dak functions it calls;
- ``dak-c-signatures`` prints the functions of the header ``dak export`` writes, from a header it writes;
- ``dak-cli`` prints ``dak COMMAND --help`` for every command, from the one parser;
- ``dak-public-names`` tables every name of ``dak``, linked to where it lives;
- a reference to a name re-exported elsewhere (``dak.fit``, ``dak.gripper.Gripper``, ``DAKModel`` in a module
  that imports it) is resolved to the object's home; a name that is nowhere documented still fails the build;
- at the start of a build, the notebooks as ``make report`` executed them (``reports/notebooks/``) are
  copied into ``docs/notebooks/`` for myst-nb to show, not to run.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import os
import re
import shutil
import tempfile
from pathlib import Path

from docutils import nodes
from docutils.parsers.rst import Directive
from sphinx import addnodes
from sphinx.errors import ExtensionError

DOCS = Path(__file__).resolve().parents[1]
ROOT = DOCS.parent
EXCEPTIONS = {"DataError", "UsageError", "OpeningError"}


def _message(node: ast.expr) -> str:
    """A raised message as a template: the f-string's fields shown as ``{...}``."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.JoinedStr):
        parts = []
        for value in node.values:
            if isinstance(value, ast.Constant):
                parts.append(str(value.value))
            else:
                parts.append("{" + ast.unparse(value.value) + "}")
        return "".join(parts)
    if isinstance(node, ast.BinOp):
        return _message(node.left) + _message(node.right)
    return "{" + ast.unparse(node) + "}"


def raised_messages(qualified: str) -> list[tuple[str, str]]:
    """``(exception, message template)`` of every raise in a dak function and the dak functions it calls."""
    module_name, name = qualified.rsplit(".", 1)
    seen: set[tuple[str, str]] = set()
    found: list[tuple[str, str]] = []

    def visit(module_name: str, name: str) -> None:
        if (module_name, name) in seen:
            return
        seen.add((module_name, name))
        module = importlib.import_module(module_name)
        tree = ast.parse(inspect.getsource(module))
        functions: dict[str, ast.AST] = {}
        for n in ast.walk(tree):  # breadth first: a module's own function wins over a method of the same name
            if isinstance(n, (ast.FunctionDef, ast.ClassDef)):
                functions.setdefault(n.name, n)
        if name not in functions:
            return
        for node in ast.walk(functions[name]):
            if isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call) and node.exc.args:
                exc = node.exc.func
                kind = exc.id if isinstance(exc, ast.Name) else getattr(exc, "attr", "")
                if kind in EXCEPTIONS:
                    entry = (kind, _message(node.exc.args[0]))
                    if entry not in found:
                        found.append(entry)
            if isinstance(node, ast.Call):
                target = node.func.id if isinstance(node.func, ast.Name) else None
                if target is None:
                    continue
                if target in functions:
                    visit(module_name, target)
                    continue
                value = getattr(module, target, None)
                home = getattr(value, "__module__", "") or ""
                if home.startswith("dak.") and home != module_name:
                    visit(home, target)
        # names imported inside the function (``from dak.x import f``) are looked up where they come from
        for node in ast.walk(functions[name]):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("dak"):
                called = {
                    c.func.id
                    for c in ast.walk(functions[name])
                    if isinstance(c, ast.Call) and isinstance(c.func, ast.Name)
                }
                for alias in node.names:
                    if alias.name in called:
                        visit(node.module, alias.name)

    visit(module_name, name)
    return found


class ErrorsDirective(Directive):
    """``.. dak-errors:: dak.io.inputs.load_angles [more.functions ...]``: a bullet list of the messages.

    Its content is a sentence for a reader of the Markdown source (GitHub shows the fence as it is, where the site
    shows the list), and is not rendered.
    """

    required_arguments = 1
    optional_arguments = 10
    has_content = True

    def run(self) -> list[nodes.Node]:
        entries: list[tuple[str, str]] = []
        for qualified in self.arguments:
            for entry in raised_messages(qualified):
                if entry not in entries:
                    entries.append(entry)
        if not entries:
            raise self.error(f"no DataError or UsageError is raised by {', '.join(self.arguments)}")
        items = nodes.bullet_list()
        for kind, message in entries:
            paragraph = nodes.paragraph()
            paragraph += nodes.literal(text=kind)
            paragraph += nodes.Text(": ")
            paragraph += nodes.literal(text=message)
            items += nodes.list_item("", paragraph)
        return [items]


def c_signatures() -> str:
    """The public functions of a header ``dak export`` writes (the paper's finger, M2, with a gripper mount)."""
    import dak

    with tempfile.TemporaryDirectory() as tmp:
        header = Path(tmp) / "dak_model.h"
        dak.export_c(dak.fit(dak.paper.angles(), dak.paper.geometry()), header, gripper_base_gap_mm=100.0)
        text = header.read_text()
    found = re.findall(r"^static inline (int|void) (dak_[a-z_]+[a-z])\(([^)]*)\)", text, flags=re.M)
    lines = [f"int {name}({args});" for kind, name, args in found if kind == "int"]
    if not lines:
        raise ExtensionError("no public function found in the exported header")
    return "\n".join(lines)


class CSignaturesDirective(Directive):
    """``.. dak-c-signatures::``: the exported header's function signatures, as a C code block."""

    def run(self) -> list[nodes.Node]:
        text = c_signatures()
        block = nodes.literal_block(text, text)
        block["language"] = "c"
        return [block]


def copy_executed_notebooks(app) -> None:
    """The notebooks ``make report`` executed, copied for myst-nb (a build without them says how to make them)."""
    source = Path(os.environ.get("DAK_EXECUTED_NOTEBOOKS", ROOT / "reports" / "notebooks"))
    target = DOCS / "notebooks"
    executed = sorted(source.glob("[0-9][0-9]-*.ipynb"))
    expected = sorted(p.name for p in (ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb"))
    if [p.name for p in executed] != expected:
        raise ExtensionError(
            "the documentation shows the notebooks as `make report` executed them: run `make report` first "
            f"(reports/notebooks/ has {len(executed)} of the {len(expected)} notebooks)"
        )
    target.mkdir(exist_ok=True)
    for stale in target.glob("*.ipynb"):
        if stale.name not in expected:
            stale.unlink()
    for path in executed:
        if not (target / path.name).exists() or (target / path.name).read_bytes() != path.read_bytes():
            shutil.copyfile(path, target / path.name)


def setup(app):
    app.add_directive("dak-errors", ErrorsDirective)
    app.add_directive("dak-c-signatures", CSignaturesDirective)
    app.add_directive("dak-public-names", PublicNamesDirective)
    app.add_directive("dak-model-example", ModelExampleDirective)
    app.add_directive("dak-cli", CliDirective)
    app.add_directive("dak-output-example", OutputExampleDirective)
    app.connect("missing-reference", resolve_reexport)
    app.connect("builder-inited", copy_executed_notebooks)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}


__all__ = ["c_signatures", "raised_messages"]


class PublicNamesDirective(Directive):
    """``.. dak-public-names::``: every name of ``dak.__all__`` and ``dak.LAZY``, linked to its home, with its summary."""

    def run(self) -> list[nodes.Node]:
        import dak

        table = nodes.table()
        group = nodes.tgroup(cols=3)
        table += group
        for width in (20, 35, 45):
            group += nodes.colspec(colwidth=width)
        head = nodes.thead()
        group += head
        row = nodes.row()
        for title in ("name", "where it lives", "what it is"):
            row += nodes.entry("", nodes.paragraph(text=title))
        head += row
        body = nodes.tbody()
        group += body
        names = [(n, "numpy only") for n in dak.__all__] + [(n, "loads pandas/statsmodels") for n in sorted(dak.LAZY)]
        for name, _ in names:
            obj = getattr(dak, name)
            home = f"{obj.__module__}.{name}"
            summary = (inspect.getdoc(obj) or "").split("\n\n")[0].replace("\n", " ")
            row = nodes.row()
            row += nodes.entry("", nodes.paragraph("", "", nodes.literal(text=f"dak.{name}")))
            ref = addnodes.pending_xref("", refdomain="py", reftype="obj", reftarget=home, refexplicit=False)
            ref += nodes.literal(text=home)
            row += nodes.entry("", nodes.paragraph("", "", ref))
            row += nodes.entry("", nodes.paragraph(text=summary))
            body += row
        return [table]


class ModelExampleDirective(Directive):
    """``.. dak-model-example::``: the model file ``dak fit`` writes for the example actuator of ``data/examples``."""

    def run(self) -> list[nodes.Node]:
        from dak.core.modelfile import model_json
        from dak.workflows.fitting import fit_files

        examples = ROOT / "data" / "examples"
        fitted = fit_files(examples / "angles_long.csv", examples / "geometry.json", "2")
        text = model_json(fitted.model, fitted.source)
        block = nodes.literal_block(text, text)
        block["language"] = "json"
        return [block]


class CliDirective(Directive):
    """``.. dak-cli::``: ``dak --help`` and every ``dak COMMAND --help``, from the one parser of :mod:`dak.cli`."""

    def run(self) -> list[nodes.Node]:
        import argparse
        import os

        from dak.cli import _parser

        os.environ["COLUMNS"] = "100"  # the width --help wraps at, the same on every machine
        parser = _parser()
        out: list[nodes.Node] = []
        text = parser.format_help()
        out.append(nodes.literal_block(text, text, language="text"))
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        summaries = {a.dest: a.help for a in sub._choices_actions}
        for name, command in sub.choices.items():
            section = nodes.section(ids=[f"dak-{name}"], names=[f"dak {name}"])
            section += nodes.title(text=f"dak {name}")
            section += nodes.paragraph(text=(summaries.get(name) or "").capitalize() + ".")
            text = command.format_help()
            section += nodes.literal_block(text, text, language="text")
            out.append(section)
        return out


def resolve_reexport(app, env, node, contnode):
    """Resolve ``dak.fit`` to ``dak.stats.fitting.fit``, and a bare ``DAKModel`` to where it lives."""
    if node.get("refdomain") != "py":
        return None
    domain = env.get_domain("py")
    target = node["reftarget"].lstrip("~.")
    documented = {name for name, *_ in domain.get_objects()}
    home = _home(target, node.get("py:module"))
    if home is None or home not in documented:
        matches = [name for name in documented if name.endswith("." + target)]
        if len(matches) != 1:
            return None
        home = matches[0]
    return domain.resolve_xref(env, node["refdoc"], app.builder, node["reftype"], home, node, contnode)


def _home(target: str, module: str | None) -> str | None:
    """The dotted name where the object ``target`` (as written, maybe relative to ``module``) is defined."""
    for base in ([module] if module else []) + [""]:
        dotted = f"{base}.{target}" if base else target
        parts = dotted.split(".")
        for cut in range(len(parts), 0, -1):
            try:
                obj = importlib.import_module(".".join(parts[:cut]))
            except ImportError:
                continue
            try:
                for attr in parts[cut:]:
                    obj = getattr(obj, attr)
            except AttributeError:
                break
            if inspect.ismodule(obj):
                return obj.__name__
            owner = getattr(obj, "__module__", None)
            qualname = getattr(obj, "__qualname__", None)
            if owner and qualname and owner.startswith("dak"):
                return f"{owner}.{qualname}"
            break
    return None


def output_example(kind: str) -> str:
    """The first rows of an output ``dak`` writes for the committed examples (``shape``, ``detections``, ``quality``)."""
    from dak.io.outputs import csv_text

    examples = ROOT / "data" / "examples"
    photos = examples / "photos"
    if kind == "shape":
        from dak.workflows.fitting import fit_files
        from dak.workflows.shaping import shape_from_file

        with tempfile.TemporaryDirectory() as tmp:
            model_path = Path(tmp) / "model.json"
            from dak.core.modelfile import save_model

            fitted = fit_files(examples / "angles_long.csv", examples / "geometry.json", "2")
            save_model(fitted.model, model_path, fitted.source)
            table = shape_from_file(model_path, ["50"], "kpa").table
    elif kind == "detections":
        from dak.workflows.measuring import detect_files

        table = detect_files([photos / "synthetic_32kPa.jpg"], "220,40,40").table
    elif kind == "quality":
        from dak.workflows.measuring import measure_files

        table = measure_files(
            photos / "IMAGES.csv", examples / "geometry.json", photos / "FRAME_checkerboard.json"
        ).quality
    else:
        raise ExtensionError(f"no output example {kind!r}")
    return csv_text(table.round(4))


class OutputExampleDirective(Directive):
    """``.. dak-output-example:: shape``: what the command writes for the examples, made when the page is built."""

    required_arguments = 1

    def run(self) -> list[nodes.Node]:
        text = output_example(self.arguments[0])
        block = nodes.literal_block(text, text, language="text")
        return [block]
