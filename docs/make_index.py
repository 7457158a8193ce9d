"""Write docs/_build/index.html: one link per rendered notebook, titled by its first heading.

Usage: python docs/make_index.py OUT_DIR NOTEBOOK.ipynb ...
"""
from __future__ import annotations

import html
import json
import sys
from pathlib import Path


def title(notebook: Path) -> str:
    """The first markdown heading of a notebook, or its file name."""
    cells = json.loads(notebook.read_text(encoding="utf-8"))["cells"]
    for cell in cells:
        if cell["cell_type"] == "markdown":
            for line in "".join(cell["source"]).splitlines():
                if line.startswith("#"):
                    return line.lstrip("#").strip()
    return notebook.stem


def main(out: str, notebooks: list[str]) -> None:
    items = "\n".join(f'<li><a href="{html.escape(Path(nb).stem)}.html">{html.escape(title(Path(nb)))}</a></li>'
                      for nb in sorted(notebooks))
    page = f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>linkage-lab course</title></head>
<body style="font-family: sans-serif; max-width: 50em; margin: 2em auto">
<h1>linkage-lab: the notebook course</h1>
<p>Unified path, motion and mixed (Alt-Burmester) synthesis of planar four-bars, after Sharma,
Purwar and Ge, ASME J. Mechanisms Robotics 11 (2019). Each chapter is a notebook rendered with
the outputs that <code>make test</code> checks with nbval.</p>
<ol start="0">
{items}
</ol>
</body></html>
"""
    Path(out).mkdir(parents=True, exist_ok=True)
    (Path(out) / "index.html").write_text(page, encoding="utf-8")
    print(f"wrote {Path(out) / 'index.html'} ({len(notebooks)} notebooks)")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])
