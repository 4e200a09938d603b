"""The documentation site (docs/): the built tree holds every public name, every subcommand and
flag, every notebook's figures; every internal link resolves; in headless Chromium sealed off the
network the pages request nothing but file: and data: URLs, and the search finds the API.

The site is built once per session (``sphinx-build -W --keep-going``: a warning fails the build)
into a temporary folder, or, with DRAKE_TAIL_DOCS_HTML set (CI, after its own build), the tree
there is checked. Without the docs extra (``pip install ".[docs]"``) the tests skip.
"""

import argparse
import html.parser
import importlib
import os
import pkgutil
import re
import subprocess
import sys
import time
import urllib.parse
from pathlib import Path

import pytest

from tests.browser import chromium, headless, outside_requests

ROOT = Path(__file__).resolve().parents[2]
LAYERS = ("model", "symbolic", "drake", "io", "analysis", "viz", "apps", "cli")
EXTERNAL = ("http:", "https:", "mailto:", "ftp:")


@pytest.fixture(scope="session")
def site(tmp_path_factory):
    """The built site's folder (index.html inside)."""
    given = os.environ.get("DRAKE_TAIL_DOCS_HTML")
    if given:
        path = Path(given).resolve()
        assert (path / "index.html").is_file(), f"DRAKE_TAIL_DOCS_HTML={given}: no index.html"
        return path
    for module in ("sphinx", "furo", "myst_nb", "sphinxarg", "jupyter_server_mathjax"):
        pytest.importorskip(module, reason='the docs extra is not installed: pip install ".[docs]"')
    out = tmp_path_factory.mktemp("site")
    start = time.perf_counter()
    build = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
         "-d", str(out / "doctrees"), str(ROOT / "docs"), str(out / "html")],
        capture_output=True, text=True, timeout=1500, check=False)
    print(f"sphinx-build: {time.perf_counter() - start:.0f} s")
    assert build.returncode == 0, build.stderr[-5000:]
    return out / "html"


class _Page(html.parser.HTMLParser):
    """The ids, links (href/src) and text of one HTML page."""

    def __init__(self):
        super().__init__()
        self.ids, self.links, self.text, self._skip = set(), [], [], 0

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:
            self.ids.add(attrs["id"])
        for key in ("href", "src"):
            if attrs.get(key) and not (tag == "link" and attrs.get("rel") == "canonical"):
                self.links.append(attrs[key])
        if tag in ("script", "style"):
            self._skip += 1

    def handle_endtag(self, tag):
        if tag in ("script", "style"):
            self._skip -= 1

    def handle_data(self, data):
        if not self._skip:
            self.text.append(data)


def _page(path: Path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    return page


def _modules(layer):
    package = importlib.import_module(f"drake_tail.{layer}")
    names = [package.__name__]
    for info in pkgutil.walk_packages(package.__path__, prefix=package.__name__ + "."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    return names


@pytest.mark.parametrize("layer", LAYERS)
def test_every_public_name_of_a_layer_is_on_its_page(site, layer):
    page = _page(site / "_generated" / "api" / f"{layer}.html")
    missing = []
    for name in _modules(layer):
        module = importlib.import_module(name)
        if name != f"drake_tail.{layer}":
            assert hasattr(module, "__all__"), name
        for member in getattr(module, "__all__", ()):
            if f"{name}.{member}" not in page.ids:
                missing.append(f"{name}.{member}")
    assert missing == [], f"not documented on the {layer} page: {missing}"


def test_the_facade_page_lists_every_facade_name(site):
    import drake_tail
    page = _page(site / "_generated" / "api" / "facade.html")
    assert {f"drake_tail.{name}" for name in drake_tail.__all__} <= page.ids


def _parsers(parser, path=("drake-tail",)):
    """``(command path, parser)`` for the parser and every subcommand below it."""
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _parsers(sub, (*path, name))


def test_cli_page_lists_every_subcommand_and_flag(site):
    from drake_tail.cli import build_parser
    page = _page(site / "cli.html")
    text = " ".join(page.text)
    commands = list(_parsers(build_parser()))
    assert len(commands) > 10
    for path, parser in commands:
        assert "-".join(path) in page.ids, f"{' '.join(path)} has no section"
        flags = set(re.findall(r"(?<![\w-])--[a-z0-9][a-z0-9-]*", parser.format_help()))
        missing = sorted(flag for flag in flags if flag not in text)
        assert missing == [], f"{' '.join(path)} --help prints {missing}; the page does not"


def test_every_notebook_page_holds_its_figures(site):
    notebooks = sorted((ROOT / "notebooks").glob("*.ipynb"))
    assert notebooks
    for notebook in notebooks:
        path = site / "_generated" / "tutorials" / f"{notebook.stem}.html"
        assert path.is_file(), path
        images = [link for link in _page(path).links
                  if link.split("?")[0].endswith((".png", ".svg", ".jpg"))
                  and "_images/" in link]
        assert images, f"{notebook.name}: no figure on its page"
        for image in images:
            file = (path.parent / urllib.parse.unquote(image.split("#")[0])).resolve()
            assert file.is_file() and file.stat().st_size > 2000, image


def test_the_gallery_shows_the_reproduced_figures(site):
    page = _page(site / "_generated" / "gallery" / "index.html")
    shown = {Path(link).name.split(".")[0] for link in page.links if "_images/" in link}
    assert {"figure3", "figure4", "table1"} <= shown


def _broken_links(root: Path):
    """Every href/src of every page that points inside the site but at no file, or at an id
    the target page does not have."""
    pages, broken = {}, []
    for path in sorted(root.rglob("*.html")):
        if "_static" in path.parts or "_downloads" in path.parts:
            continue
        pages[path] = _page(path)
    for path, page in pages.items():
        for link in page.links:
            if link.startswith(EXTERNAL) or link.startswith(("data:", "javascript:")):
                continue
            target, _, fragment = link.partition("#")
            target = urllib.parse.unquote(target.split("?")[0])
            file = (path.parent / target).resolve() if target else path
            if not file.exists():
                broken.append(f"{path.relative_to(root)}: {link}")
            elif fragment and file.suffix == ".html":
                ids = (pages.get(file) or _page(file)).ids
                if urllib.parse.unquote(fragment) not in ids:
                    broken.append(f"{path.relative_to(root)}: {link} (no such id)")
    return pages, broken


def test_every_internal_link_resolves(site):
    pages, broken = _broken_links(site)
    assert len(pages) > 15
    assert broken == []


def test_no_page_shows_an_error_message(site):
    """No docutils system message rendered into a page, and no local table of contents (furo
    shows its own and paints an error over a ``contents`` directive; neither warns)."""
    for path in site.rglob("*.html"):
        if "_static" in path.parts or "_downloads" in path.parts:
            continue
        text = path.read_text(encoding="utf-8")
        assert 'class="system-message"' not in text, path
        assert '<nav class="contents' not in text, path


def test_the_link_check_finds_a_broken_link(tmp_path):
    (tmp_path / "a.html").write_text('<p id="here"><a href="b.html#nowhere">b</a>'
                                     '<a href="missing.html">m</a><a href="#here">h</a>'
                                     '<a href="https://example.org/">x</a></p>')
    (tmp_path / "b.html").write_text('<p id="there">b</p>')
    _, broken = _broken_links(tmp_path)
    assert broken == ["a.html: b.html#nowhere (no such id)", "a.html: missing.html"]


def _browser():
    browser = chromium()
    if browser is None:
        pytest.skip("Chromium is not installed (.ci/run installs Debian's chromium)")
    return browser


def _load(browser, url, tmp_path, name, budget_ms=4000):
    """Load ``url`` offline; return (the DOM after the scripts ran, the outside requests)."""
    net_log = tmp_path / f"{name}.json"
    run = headless(browser, url, profile=tmp_path / f"profile-{name}", net_log=net_log,
                   budget_ms=budget_ms, args=["--dump-dom"])
    if not run.stdout.strip():
        pytest.skip(f"Chromium printed no DOM on this machine: {run.stderr[-500:]}")
    return run.stdout, outside_requests(net_log)


def test_pages_load_offline_in_headless_chromium(site, tmp_path):
    """The home page, the API page of the drake layer, a tutorial with math and figures and the
    CLI page request nothing but file: and data: URLs; MathJax (bundled) typesets the math."""
    browser = _browser()
    pages = {"index": site / "index.html", "drake": site / "_generated/api/drake.html",
             "tutorial": site / "_generated/tutorials/02_holonomy.html",
             "cli": site / "cli.html"}
    for name, path in pages.items():
        dom, outside = _load(browser, path.as_uri(), tmp_path, name)
        assert outside == [], f"{name}: requested {outside}"
        assert "furo" in dom or "sidebar" in dom
        if name == "tutorial":
            assert 'class="MathJax' in dom, "MathJax did not typeset the notebook's math"


def test_a_planted_external_url_is_caught(site, tmp_path):
    """The same check on a copy of the home page (beside the site, so that the shared tree is
    left alone) with an image and a script from outside: both are caught."""
    browser = _browser()
    html_text = (site / "index.html").read_text(encoding="utf-8").replace(
        "</body>", '<img src="https://example.org/planted.png">'
        '<script src="https://cdn.example.org/planted.js"></script></body>')
    copy = tmp_path / "planted.html"
    copy.write_text(html_text, encoding="utf-8")
    _, outside = _load(browser, copy.as_uri(), tmp_path, "planted")
    assert "https://example.org/planted.png" in outside, outside
    assert "https://cdn.example.org/planted.js" in outside, outside


@pytest.mark.parametrize("query, expected", [
    ("simulate", "drake_tail.drake.maneuver.simulate"),
    ("DrakeTailError", "drake_tail.model.errors.DrakeTailError")])
def test_search_finds_the_api(site, tmp_path, query, expected):
    browser = _browser()
    url = (site / "search.html").as_uri() + "?" + urllib.parse.urlencode({"q": query})
    dom, outside = _load(browser, url, tmp_path, query, budget_ms=8000)
    assert outside == []
    results = dom.split('id="search-results"', 1)[-1]
    assert f"#{expected}" in results, f"search for {query!r}: {expected} not among the results"
