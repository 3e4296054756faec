"""The package's hygiene and install docs: LICENSE, a Keep a Changelog entry for the
version, the glTFast version that compiles with HDRP 17, the git URL with its
`?path=` and the tarball route as numbered steps, and no claim that Unity's
Import Raw reads heights as v / 65535."""
from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from sketch2scene.upm import pack

REPO = Path(__file__).resolve().parents[2]
PKG = REPO / "unity_package"
MANIFEST = json.loads((PKG / "package.json").read_text())
GIT_URL = "https://<host>/<repo>.git?path=/unity_package"


def _version(v: str) -> tuple[int, ...]:
    return tuple(int(x) for x in re.match(r"^(\d+)\.(\d+)\.(\d+)$", v).groups())


def test_license_files_are_apache_2_and_identical():
    assert MANIFEST["license"] == "Apache-2.0"
    root, package = (REPO / "LICENSE").read_text(), (PKG / "LICENSE.md").read_text()
    assert root == package
    assert "Apache License" in root and "Version 2.0, January 2004" in root
    assert "TERMS AND CONDITIONS FOR USE, REPRODUCTION, AND DISTRIBUTION" in root


def test_changelog_has_a_dated_entry_for_the_version():
    text = (PKG / "CHANGELOG.md").read_text()
    assert "[Keep a Changelog](https://keepachangelog.com/" in text
    headings = re.findall(r"^## \[([^\]]+)\](?: - (\d{4}-\d{2}-\d{2}))?$", text, re.M)
    assert headings[0] == ("Unreleased", "")
    assert (MANIFEST["version"], headings[1][1]) == headings[1] and headings[1][1]
    for line in re.findall(r"^## .*$", text, re.M):
        assert re.fullmatch(r"## \[(Unreleased|\d+\.\d+\.\d+)\]( - \d{4}-\d{2}-\d{2})?", line), line
    for line in re.findall(r"^### .*$", text, re.M):
        assert line[4:] in {"Added", "Changed", "Deprecated", "Removed", "Fixed", "Security"}, line


def test_gltfast_is_a_6x_release_with_the_hdrp_17_fix():
    v = _version(MANIFEST["dependencies"]["com.unity.cloud.gltfast"])
    assert v[0] == 6 and v >= (6, 3, 0)
    for doc in (PKG / "README.md", PKG / "CHANGELOG.md"):
        assert MANIFEST["dependencies"]["com.unity.cloud.gltfast"] in doc.read_text(), doc


def _numbered(text: str, after: str) -> list[str]:
    """The numbers of the list that follows the first line containing `after`."""
    block = []
    for line in text[text.index(after):].splitlines()[1:]:
        m = re.match(r"^(\d+)\. ", line)
        if m:
            block.append(m.group(1))
        elif block and line and not line.startswith(" "):
            break
    return block


@pytest.mark.parametrize("doc", ["README.md", "unity_package/README.md", "unity_package/Documentation~/index.md"])
def test_install_docs_give_the_git_url_and_the_tarball_route_as_steps(doc):
    text = (REPO / doc).read_text()
    assert GIT_URL in text
    assert "Add package from git URL" in text and "Add package from tarball" in text
    assert "make unity-package" in text and f"build/{pack.tarball_name(PKG)}" in text
    for route in ("From git", "From a tarball"):
        steps = _numbered(text, route)
        assert steps == [str(i) for i in range(1, len(steps) + 1)] and len(steps) >= 3, (doc, route, steps)


def test_no_doc_claims_import_raw_reads_v_over_65535():
    for doc in [REPO / "README.md", REPO / "docs" / "bundle-format.md", PKG / "README.md", PKG / "Documentation~" / "index.md"]:
        text = doc.read_text()
        assert not re.search(r"exactly what Unity's Terrain \*Import Raw\* reads", text), doc
    assert "divides by 65536" in (REPO / "docs" / "bundle-format.md").read_text()
