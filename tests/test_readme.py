"""README.md is the front door: short, and every page it links exists in the repository and
on the documentation site (the guide pages are in the site's table of contents)."""

import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[1]
#: The front door's length bound (the detail lives on the site).
MAX_LINES = 150


def test_readme_is_short_and_its_links_exist_on_the_site():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= MAX_LINES
    toc = (ROOT / "docs" / "index.rst").read_text()
    links = re.findall(r"\]\(([^)#]+)\)", text)
    local = [t for t in links if not t.startswith(("http:", "https:"))]
    assert local, "the README links no page"
    for target in local:
        assert (ROOT / target).exists(), target
        if target.startswith("docs/guide/"):
            page = target[len("docs/") :].removesuffix(".md")
            assert f"   {page}\n" in toc, f"{target} is not in the site's table of contents"


def test_every_guide_page_is_on_the_site():
    toc = (ROOT / "docs" / "index.rst").read_text()
    for page in sorted((ROOT / "docs" / "guide").glob("*.md")):
        assert f"   guide/{page.stem}\n" in toc, page.name
