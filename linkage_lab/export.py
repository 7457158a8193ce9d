"""A synthesized four-bar as parts to make: SVG for a laser cutter, DXF for CAD.

Each moving link is an outline with a pin hole at each of its joints: the
input crank (A0, A), the coupler plate (A, B and the coupler point P) and the
output link (B0, B); the ground is a base plate with its two fixed pivots
(A0, B0). An outline is the convex hull of circles of half the link width
around the joints (two joints: a slot-shaped bar; three: a rounded triangle),
so every hole has the same ring of material around it. The parts are laid out
side by side, each turned so that its first two joints lie along x; the
distances between the holes of a part are the linkage's link lengths, in the
problem's unit.

Only RR-RR four-bars are exported (a slider's guide is not a part cut from a
sheet). DXF needs ezdxf (``pip install 'linkage-lab[cad]'``); SVG needs nothing.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from .errors import ProblemError

__all__ = ["WIDTH_OF_SHORTEST", "HOLE_OF_WIDTH", "MM_PER_UNIT", "DXF_UNITS", "Part", "Parts", "convex_hull",
           "rounded_outline", "linkage_parts", "part_radius", "sheet_size", "svg_document", "write_svg",
           "require_ezdxf", "dxf_document", "write_dxf"]

# Defaults, relative to the shortest distance between two joints of one part: a link a fifth
# of that wide keeps each bar at least five times as long as it is wide, and holes half the
# width across leave a ring of a quarter width around every pin.
WIDTH_OF_SHORTEST = 0.2
HOLE_OF_WIDTH = 0.5
MM_PER_UNIT = {"mm": 1.0, "cm": 10.0, "in": 25.4}
DXF_UNITS = {"mm": 4, "cm": 5, "in": 1}  # the $INSUNITS codes of the DXF reference


@dataclass(frozen=True)
class Part:
    """One part: its joints (hole centres) and its outline, in the sheet's layout.

    Attributes
    ----------
    name : str
        "base plate", "input crank", "coupler" or "output link".
    joint_names : tuple of str
        "A0", "A", "B", "B0", "P".
    joints : tuple of complex
        Hole centres, in the problem's unit, placed on the sheet.
    outline : list of (complex, float)
        The closed outline as vertices with the DXF bulge of the segment that
        leaves each (0: straight; tan(θ/4) for a counter-clockwise arc of angle θ).

    Examples
    --------
    The coupler of Example 2's best linkage: three holes, at its two moving
    pivots and its coupler point, as far apart as the linkage has them:

    >>> from linkage_lab import load_problem, synthesize
    >>> data = synthesize(load_problem("data/examples/example2.json")).to_dict()
    >>> coupler = linkage_parts(data).links[1]
    >>> coupler.name, coupler.joint_names
    ('coupler', ('A', 'B', 'P'))
    >>> A, B, P = coupler.joints
    >>> best = data["linkages"][0]
    >>> a, b = (complex(*q) for q in best["moving_pivots"])
    >>> p = complex(*best["coupler_point"])
    >>> bool(np.allclose([abs(P - A), abs(P - B), abs(B - A)], [abs(p - a), abs(p - b), abs(b - a)]))
    True
    >>> round(abs(P - A), 3), round(abs(P - B), 3)
    (2.569, 6.093)
    """

    name: str
    joint_names: tuple[str, ...]
    joints: tuple[complex, ...]
    outline: tuple[tuple[complex, float], ...]


@dataclass(frozen=True)
class Parts:
    """The parts of one linkage: ``base`` and ``links``, with the width and hole diameter used.

    Attributes
    ----------
    base : Part
        The base plate, holes at the fixed pivots.
    links : tuple of Part
        Input crank, coupler, output link.
    width, hole : float
        Link width and pin-hole diameter, in the problem's unit.
    notes : tuple of str
        What the layout changed (a coupler point inside a pivot's hole gets none).

    Examples
    --------
    By default a link is a fifth of the shortest joint distance wide (Example 2's
    input crank, 4.711 long) and a hole half a link wide:

    >>> from linkage_lab import load_problem, synthesize
    >>> parts = linkage_parts(synthesize(load_problem("data/examples/example2.json")).to_dict())
    >>> crank = parts.links[0]
    >>> round(abs(crank.joints[1] - crank.joints[0]), 3), round(parts.width, 4), round(parts.hole, 4)
    (4.711, 0.9422, 0.4711)
    """

    base: Part
    links: tuple[Part, ...]
    width: float
    hole: float
    notes: tuple[str, ...] = ()

    @property
    def all(self) -> tuple[Part, ...]:
        return (self.base,) + self.links


def convex_hull(points) -> list[complex]:
    """Vertices of the convex hull, counter-clockwise (Andrew's monotone chain); collinear ones dropped.

    Parameters
    ----------
    points : iterable of complex

    Returns
    -------
    list of complex
        The hull's vertices, from the lowest-leftmost; fewer than three points as given (sorted).

    Examples
    --------
    >>> convex_hull([0, 2, 1j, 1 + 0.1j, 2 + 2j])
    [0j, (2+0j), (2+2j), 1j]
    """
    pts = sorted(set(complex(p) for p in points), key=lambda p: (p.real, p.imag))
    if len(pts) < 3:
        return pts

    def cross(o, a, b):
        return (a - o).real * (b - o).imag - (a - o).imag * (b - o).real

    lower: list[complex] = []
    upper: list[complex] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def rounded_outline(joints, radius: float) -> tuple[tuple[complex, float], ...]:
    """The convex hull of circles of ``radius`` around ``joints``: vertices and bulges, counter-clockwise.

    Along each hull edge a straight segment offset outwards by ``radius``; round
    each hull vertex an arc of ``radius`` through the turn between the edges.

    Parameters
    ----------
    joints : iterable of complex
        Hole centres.
    radius : float
        Half the part's width.

    Returns
    -------
    tuple of (complex, float)
        Vertices, each with the DXF bulge of the segment leaving it (0 straight, 1 a half circle).

    Examples
    --------
    >>> outline = rounded_outline([0, 4], 1.0)      # a bar 4 long between centres, 2 wide
    >>> [(complex(round(p.real, 9), round(p.imag, 9)), round(b, 9)) for p, b in outline]
    [(-1j, 0.0), ((4-1j), 1.0), ((4+1j), 0.0), (1j, 1.0)]
    """
    hull = convex_hull(joints)
    if len(hull) == 1:
        c = hull[0]
        return ((c - radius, 1.0), (c + radius, 1.0))
    k = len(hull)
    normals = []
    for i in range(k):
        d = hull[(i + 1) % k] - hull[i]
        normals.append(-1j * d / abs(d))  # outward: right of a counter-clockwise edge
    out = []
    for i in range(k):
        a, b = hull[i], hull[(i + 1) % k]
        n, n_next = normals[i], normals[(i + 1) % k]
        turn = math.atan2((n.conjugate() * n_next).imag, (n.conjugate() * n_next).real)
        if turn < 0:
            turn += 2 * math.pi
        out.append((a + radius * n, 0.0))
        out.append((b + radius * n, math.tan(turn / 4)))
    return tuple(out)


def _segments(outline):
    """(start, end, bulge) of each segment of a closed outline."""
    k = len(outline)
    return [(outline[i][0], outline[(i + 1) % k][0], outline[i][1]) for i in range(k)]


def linkage_parts(data: dict, rank: int = 1, width: float | None = None, hole: float | None = None) -> Parts:
    """The parts of the ``rank``-th linkage of a result (``to_dict()`` / ``--out`` file).

    Parameters
    ----------
    data : dict
        A result as :func:`linkage_lab.problem.load_result` reads it.
    rank : int
        1 for the best linkage.
    width, hole : float, optional
        Link width and pin-hole diameter in the problem's unit (defaults:
        ``WIDTH_OF_SHORTEST`` of the shortest joint distance, ``HOLE_OF_WIDTH`` of the width).

    Returns
    -------
    Parts
        The four parts laid out on one sheet, one above the other.

    Raises
    ------
    ProblemError
        No such linkage, a prismatic dyad, or holes that would not fit.

    Examples
    --------
    >>> data = {"dyads": [{"type": "RR"}, {"type": "RR"}], "linkages": [{"dyads": [0, 1],
    ...         "fixed_pivots": [[0, 0], [4, 0]], "moving_pivots": [[0, 1], [4, 3]], "coupler_point": [2, 4]}]}
    >>> parts = linkage_parts(data)
    >>> [p.name for p in parts.all], round(parts.width, 3), round(parts.hole, 3)
    (['base plate', 'input crank', 'coupler', 'output link'], 0.2, 0.1)
    >>> crank = parts.links[0]
    >>> round(abs(crank.joints[1] - crank.joints[0]), 9)
    1.0
    """
    linkages = data.get("linkages") or []
    if not linkages:
        raise ProblemError("result", "has no linkage", "solve a problem that gives one, then export it")
    if not 1 <= rank <= len(linkages):
        raise ProblemError("--rank", f"is {rank} but the result has {len(linkages)} linkage"
                           + ("s" if len(linkages) > 1 else ""), f"choose 1 to {len(linkages)}")
    lk = linkages[rank - 1]
    types = [data["dyads"][i]["type"] for i in lk["dyads"]]
    if types != ["RR", "RR"] or None in lk["fixed_pivots"] or None in lk["moving_pivots"]:
        raise ProblemError(f"linkage of rank {rank}", f"has a {'-'.join(types)} pair of dyads",
                           "export an RR-RR linkage (a prismatic guide is not cut from a sheet)")
    (a0, b0), (a, b), p = ([complex(*q) for q in lk["fixed_pivots"]], [complex(*q) for q in lk["moving_pivots"]],
                           complex(*lk["coupler_point"]))
    groups = [("base plate", ("A0", "B0"), (a0, b0)), ("input crank", ("A0", "A"), (a0, a)),
              ("coupler", ("A", "B", "P"), (a, b, p)), ("output link", ("B0", "B"), (b0, b))]
    shortest = min(abs(qs[1] - qs[0]) for _, _, qs in groups)  # every link length and the ground
    if shortest <= 0:
        raise ProblemError(f"linkage of rank {rank}", "has a link of zero length", "export another linkage")
    width = WIDTH_OF_SHORTEST * shortest if width is None else float(width)
    hole = HOLE_OF_WIDTH * width if hole is None else float(hole)
    if hole >= width:
        raise ProblemError("--hole", f"is {hole:.4g}, not less than the link width {width:.4g}",
                           "give a smaller hole or a wider link (--width)")
    if hole >= shortest:
        raise ProblemError("--hole", f"is {hole:.4g}, so the holes of the shortest link ({shortest:.4g}) overlap",
                           "give a smaller hole")
    notes = []
    if min(abs(p - a), abs(p - b)) < hole:
        notes.append("the coupler point lies within a hole of a moving pivot: it has no hole of its own")
        groups[2] = ("coupler", ("A", "B"), (a, b))
    parts = []
    y = width  # a link's width of margin round the sheet and between parts
    for name, names, qs in groups:
        radius = part_radius(name, width)
        turn = complex(np.exp(-1j * np.angle(qs[1] - qs[0])))
        local = [(q - qs[0]) * turn for q in qs]
        low = complex(min(q.real for q in local), min(q.imag for q in local)) - radius * (1 + 1j)
        high = max(q.imag for q in local) + radius
        shift = complex(width, y) - low
        parts.append(Part(name, names, tuple(q + shift for q in local),
                          tuple((v + shift, bulge) for v, bulge in rounded_outline(local, radius))))
        y += high - low.imag + width
    return Parts(parts[0], tuple(parts[1:]), float(width), float(hole), tuple(notes))


def part_radius(name: str, width: float) -> float:
    """Half the width of a part's outline round its joints: the base plate is twice as wide as a link.

    Parameters
    ----------
    name : str
        The part's name (:attr:`Part.name`).
    width : float
        The link width.

    Returns
    -------
    float

    Examples
    --------
    >>> part_radius("base plate", 0.2), part_radius("coupler", 0.2)
    (0.2, 0.1)
    """
    return width if name == "base plate" else width / 2


def sheet_size(parts: Parts) -> tuple[float, float]:
    """Width and height of the laid-out sheet (problem's unit), a link width of margin round it.

    Parameters
    ----------
    parts : Parts

    Returns
    -------
    (float, float)
        Width, height.

    Examples
    --------
    Example 2's best linkage needs a sheet of 13.5 by 11.2 (its positions' unit):

    >>> from linkage_lab import load_problem, synthesize
    >>> parts = linkage_parts(synthesize(load_problem("data/examples/example2.json")).to_dict())
    >>> [round(v, 2) for v in sheet_size(parts)]
    [13.5, 11.22]
    """
    xmax = max(q.real + part_radius(p.name, parts.width) for p in parts.all for q in p.joints)
    ymax = max(q.imag + part_radius(p.name, parts.width) for p in parts.all for q in p.joints)
    return xmax + parts.width, ymax + parts.width


def svg_document(parts: Parts, unit: str = "mm") -> str:
    """The parts as an SVG document: one ``<g class="part">`` each, an outline path and its hole circles.

    Lengths are in the problem's unit (the viewBox), and the document's size says
    what that unit is (``unit``), so a laser cutter's software reads it to scale.
    Strokes only, no fill; y points up as in the problem (the sheet is flipped).

    Parameters
    ----------
    parts : Parts
    unit : str
        What one unit of the problem is: "mm", "cm" or "in".

    Returns
    -------
    str
        The SVG document, with its XML declaration.

    Examples
    --------
    Four parts, nine holes (two in each link, three in the coupler):

    >>> from linkage_lab import load_problem, synthesize
    >>> parts = linkage_parts(synthesize(load_problem("data/examples/example2.json")).to_dict())
    >>> svg = svg_document(parts, "mm")
    >>> svg.count('class="part"'), svg.count('class="hole"'), 'width="13.499mm"' in svg
    (4, 9, True)
    """
    w, h = sheet_size(parts)
    stroke = 0.1 / MM_PER_UNIT[unit] if unit in MM_PER_UNIT else 0.01
    ns = "http://www.w3.org/2000/svg"
    ET.register_namespace("", ns)
    root = ET.Element(f"{{{ns}}}svg", {"width": f"{w:.6g}{unit}", "height": f"{h:.6g}{unit}",
                                       "viewBox": f"0 0 {w:.6g} {h:.6g}", "version": "1.1"})
    ET.SubElement(root, f"{{{ns}}}title").text = "linkage-lab parts: outlines and pin holes"
    flip = lambda z: (z.real, h - z.imag)  # noqa: E731 - the sheet's y axis points down in SVG
    for part in parts.all:
        g = ET.SubElement(root, f"{{{ns}}}g", {"class": "part", "id": part.name.replace(" ", "-")})
        ET.SubElement(g, f"{{{ns}}}title").text = f"{part.name}: joints {', '.join(part.joint_names)}"
        radius = part_radius(part.name, parts.width)
        start = flip(part.outline[0][0])
        d = [f"M {start[0]:.6f} {start[1]:.6f}"]
        for a, b, bulge in _segments(part.outline):
            x, y = flip(b)
            if bulge == 0:
                d.append(f"L {x:.6f} {y:.6f}")
            else:
                large = 1 if abs(4 * math.atan(bulge)) > math.pi else 0
                # counter-clockwise in the problem's frame is clockwise once y is flipped: sweep 0
                d.append(f"A {radius:.6f} {radius:.6f} 0 {large} 0 {x:.6f} {y:.6f}")
        d.append("Z")
        style = f"fill:none;stroke:#ff0000;stroke-width:{stroke:.6g}"
        ET.SubElement(g, f"{{{ns}}}path", {"class": "outline", "d": " ".join(d), "style": style})
        for name, q in zip(part.joint_names, part.joints):
            x, y = flip(q)
            ET.SubElement(g, f"{{{ns}}}circle", {"class": "hole", "id": f"{part.name.replace(' ', '-')}-{name}",
                                                  "cx": f"{x:.6f}", "cy": f"{y:.6f}", "r": f"{parts.hole / 2:.6f}",
                                                  "style": style})
    return ET.tostring(root, encoding="unicode", xml_declaration=True)


def write_svg(parts: Parts, path, unit: str = "mm") -> None:
    """Write :func:`svg_document` to ``path``.

    Parameters
    ----------
    parts : Parts
    path : str or os.PathLike
    unit : str
        "mm", "cm" or "in".

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from linkage_lab import load_problem, synthesize
    >>> parts = linkage_parts(synthesize(load_problem("data/examples/example2.json")).to_dict())
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "parts.svg"
    >>> write_svg(parts, path)
    >>> path.read_text(encoding="utf-8") == svg_document(parts)
    True
    """
    with open(path, "w", encoding="utf-8") as f:
        f.write(svg_document(parts, unit))


def require_ezdxf():
    """ezdxf, or a ProblemError saying how to install it.

    Returns
    -------
    module
        The ezdxf package.

    Raises
    ------
    ProblemError
        Without ezdxf: ``pip install 'linkage-lab[cad]'``.

    Examples
    --------
    >>> require_ezdxf().__name__
    'ezdxf'
    """
    try:
        import ezdxf
    except ImportError:
        raise ProblemError("--dxf", "needs the ezdxf package", "install it: pip install 'linkage-lab[cad]'") from None
    return ezdxf


def dxf_document(parts: Parts, unit: str = "mm"):
    """The parts as an ezdxf document: a closed LWPOLYLINE (with arc bulges) a part, a CIRCLE a hole.

    Outlines on layer OUTLINE, holes on layer HOLES; ``$INSUNITS`` says what a unit is.

    Parameters
    ----------
    parts : Parts
    unit : str
        "mm", "cm" or "in".

    Returns
    -------
    ezdxf.document.Drawing

    Examples
    --------
    >>> from linkage_lab import load_problem, synthesize
    >>> parts = linkage_parts(synthesize(load_problem("data/examples/example2.json")).to_dict())
    >>> doc = dxf_document(parts, "mm")
    >>> msp = doc.modelspace()
    >>> len(msp.query("LWPOLYLINE")), len(msp.query("CIRCLE")), doc.header["$INSUNITS"]
    (4, 9, 4)
    """
    ezdxf = require_ezdxf()
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = DXF_UNITS[unit]
    doc.layers.add("OUTLINE", color=1)
    doc.layers.add("HOLES", color=5)
    msp = doc.modelspace()
    for part in parts.all:
        msp.add_lwpolyline([(v.real, v.imag, bulge) for v, bulge in part.outline], format="xyb", close=True,
                           dxfattribs={"layer": "OUTLINE"})
        for q in part.joints:
            msp.add_circle((q.real, q.imag), parts.hole / 2, dxfattribs={"layer": "HOLES"})
    return doc


def write_dxf(parts: Parts, path, unit: str = "mm") -> None:
    """Write :func:`dxf_document` to ``path``.

    Parameters
    ----------
    parts : Parts
    path : str or os.PathLike
    unit : str
        "mm", "cm" or "in".

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import ezdxf
    >>> from linkage_lab import load_problem, synthesize
    >>> parts = linkage_parts(synthesize(load_problem("data/examples/example2.json")).to_dict())
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "parts.dxf"
    >>> write_dxf(parts, path)
    >>> len(ezdxf.readfile(path).modelspace().query("CIRCLE"))
    9
    """
    dxf_document(parts, unit).saveas(str(path))
