"""The records of a synthesis and the one way they are scored and ranked.

:class:`Linkage` is one four-bar on one circuit with the paper's errors (Sec. 6);
:class:`SynthesisResult` everything :func:`linkage_lab.synthesize` found, best
first; :func:`score` the paper's errors in one number (mean path error over the
positions' RMS radius plus max angle error, both dimensionless), which with the
worst transmission angle and the size makes the design score of
:mod:`linkage_lab.quality`; :func:`rank_linkages` the ranking every driver
(``synthesize``, the refinement, the batch) uses: defect-free first, then
those that keep every given MIC (:func:`keeps_mic`), then by the design score
(``rank_by="quality"``, the default) or by :func:`score` (``"error"``);
(:func:`linkage_lab.lost_mic.note_lost_mic` says where the best does not keep
a given MIC). :class:`Refinement` is what the refinement carries from one of
its stages to the next on a result (:mod:`linkage_lab.refine`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .defects import Defects
from .dyads import Dyad
from .fourbar import FourBar
from .frame import Frame
from .fourier import TaskCurve
from .gmanifold import ManifoldFit
from .input_link import given_mic
from .io import result_to_dict
from .metrics import CircuitErrors
from .orientation import MSP
from .problem import Problem
from .quality import SHORT_LINK, Quality, assess_fourbar, is_degenerate, task_extent

__all__ = ["Case", "Frame", "OrientationSet", "Linkage", "Refinement", "SynthesisResult", "TIE", "RANK_BY", "score",
           "rank_key", "has_defect", "keeps_mic", "assess", "rank_linkages", "plural"]


def plural(k: int, word: str) -> str:
    """``k`` and ``word``, in the plural unless k is 1.

    Parameters
    ----------
    k : int
    word : str
        The singular (an "s" makes the plural).

    Returns
    -------
    str

    Examples
    --------
    >>> plural(1, "dyad"), plural(3, "dyad")
    ('1 dyad', '3 dyads')
    """
    return f"{k} {word}" + ("" if k == 1 else "s")


def score(errors: CircuitErrors, size: float) -> float:
    """The ranking score of a linkage: mean path error / ``size`` + max angle error (0 without poses).

    Both terms are dimensionless (``size`` is the positions' RMS radius), so the
    score does not change when the problem is moved, turned or scaled.

    Parameters
    ----------
    errors : CircuitErrors
        ``mean_path_error`` and ``max_angle_error`` (None without poses).
    size : float
        The positions' RMS radius (:attr:`Frame.scale`).

    Returns
    -------
    float

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> score(SimpleNamespace(mean_path_error=0.2, max_angle_error=0.01), 2.0)
    0.11
    >>> score(SimpleNamespace(mean_path_error=0.2, max_angle_error=None), 2.0)
    0.1
    """
    return float(errors.mean_path_error / size + (errors.max_angle_error or 0.0))


@dataclass(frozen=True)
class Case:
    """The problem's cell of Table 1 and how each stage is constrained.

    Attributes
    ----------
    m, n : int
        Poses and path points.
    table1 : str
        The cell's entry in Table 1 ("FD", "FD*", "1 MIC", "2 MIC*", "1 MOC", ...).
    msp : str
        "over-constrained", "fully constrained", "path" (no poses) or "none" (no path points).
    motion : str
        "over-constrained" or "fully constrained" G-manifold fit.
    mixed_constraints, motion_constraint_rows : int
        MIC given, and conditions the MOC impose.

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> from linkage_lab.synthesis import classify
    >>> rng = np.random.default_rng(2)
    >>> case = classify(sample_problem(random_grashof_fourbar(rng), 3, 5, rng))
    >>> case.table1, case.msp, case.motion
    ('FD', 'fully constrained', 'over-constrained')
    """

    m: int
    n: int
    table1: str
    msp: str
    motion: str
    mixed_constraints: int
    motion_constraint_rows: int

    def to_dict(self) -> dict:
        """The case as plain data (the result file's ``case``).

        Returns
        -------
        dict

        Examples
        --------
        >>> from linkage_lab import load_problem, synthesize
        >>> result = synthesize(load_problem("data/examples/example2.json"))
        >>> result.case.to_dict()["table1"], result.case.to_dict()["msp"]
        ('FD', 'fully constrained')
        """
        return dict(self.__dict__)


@dataclass(frozen=True)
class Refinement:
    """What the refinement (:mod:`linkage_lab.refine`) knows of a result between its stages.

    Attributes
    ----------
    declined : tuple or None
        ``(sense, t, SynthesisResult)``: a re-solve of the re-parametrization
        that did not improve, kept so that the alternation refines it instead
        of solving at the same t_i again.
    converged : tuple of Linkage
        Refined linkages at a least-squares minimum (solved again at their
        crank angles, they would only be refined back to themselves).
    fits : tuple of (Linkage, fit)
        Each refined linkage with the least-squares fit it came from: the
        polish continues that fit.
    cost : float
        The least cost (half the sum of squared residuals) of the finalists
        carried on so far; a declined solve's starts must beat it.

    Examples
    --------
    >>> from dataclasses import replace
    >>> state = Refinement()
    >>> state.declined, state.converged, state.cost
    (None, (), inf)
    >>> replace(state, cost=0.5).cost   # frozen: each stage makes a new one
    0.5
    """

    declined: tuple | None = None
    converged: tuple = ()
    fits: tuple = ()
    cost: float = math.inf


@dataclass(frozen=True)
class OrientationSet:
    """One way of turning all positions into poses, and its G-manifold fit.

    Attributes
    ----------
    sense : str or None
        "ccw" or "cw": the crank's sense along the input order (None with no path points).
    curve : TaskCurve or None
        The Fourier task curve (in the computation's coordinates).
    msp : MSP or None
        Mixed synthesis parameters (in the computation's coordinates).
    orientations : ndarray
        One angle per position: given at poses, from Eq. 16 at path points.
    modulus : ndarray
        |right-hand side of Eq. 16| at each position (1 is perfectly consistent).
    fit : ManifoldFit
        Singular values and pencil of the constrained G-manifold fit.
    reached_by : int or None
        With a MIC: the dyad (index into ``SynthesisResult.dyads``) at whose reach of
        every path point the orientations are taken (:mod:`linkage_lab.reach`);
        None where they are Eq. 16's (or given).

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> from linkage_lab.synthesis import synthesize
    >>> rng = np.random.default_rng(2)
    >>> sets = synthesize(sample_problem(random_grashof_fourbar(rng), 3, 5, rng)).orientation_sets
    >>> [s.sense for s in sets], sets[0].orientations.shape
    (['ccw', 'cw'], (8,))
    """

    sense: str | None
    curve: TaskCurve | None
    msp: MSP | None
    orientations: np.ndarray
    modulus: np.ndarray
    fit: ManifoldFit
    reached_by: int | None = None


@dataclass(frozen=True)
class Linkage:
    """One four-bar on one circuit, with the paper's errors.

    Attributes
    ----------
    dyads : (int, int)
        Indices of its input and output dyads in :attr:`SynthesisResult.dyads`.
    orientation_set : int
        The orientation set its dyads were fitted to.
    fourbar : FourBar
    circuit : int
        Which of ``fourbar.circuits()`` meets the positions.
    errors : CircuitErrors
        The paper's errors on that circuit (Sec. 6).
    grashof : str
        The Grashof type ("crank-rocker", ...).
    configuration : dict
        The assembled configuration of position 1, on the linkage's circuit:
        the one nearest to position 1, or with a crank MIC the one where the
        crank points in the MIC's direction θ1 + φ0 if the circuit reaches it
        (:func:`linkage_lab.metrics.read_at_crank`); ``fixed`` and ``moving``
        pivots (fixed frame), coupler ``point`` and ``angle``.
    score : float
        :func:`score`: the paper's errors in one number (the ``rank_by="error"`` key).
    defects : Defects or None
        Circuit, branch and order defects (:mod:`linkage_lab.defects`).
    refined : bool
        Whether it came from the least-squares refinement (:mod:`linkage_lab.refine`).
    quality : Quality or None
        The design score and its terms (:mod:`linkage_lab.quality`: the
        ``rank_by="quality"`` key; :func:`rank_linkages` fills it in where it is None).
    mic : tuple of str
        The MIC that the input dyad (``fourbar.input``) carries exactly, out of
        "fixed_pivot", "crank", "coupler"; empty when the problem has none.

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> from linkage_lab.synthesis import synthesize
    >>> rng = np.random.default_rng(2)
    >>> best = synthesize(sample_problem(random_grashof_fourbar(rng), 5, 0, rng)).best  # five exact poses
    >>> best.score < 1e-9, best.defects.defect_free, best.refined
    (True, True, False)
    """

    dyads: tuple[int, int]
    orientation_set: int
    fourbar: FourBar
    circuit: int
    errors: CircuitErrors
    grashof: str
    configuration: dict
    score: float
    defects: Defects | None = None
    refined: bool = False
    quality: Quality | None = None
    mic: tuple[str, ...] = ()

    @property
    def mean_path_error(self) -> float:
        return self.errors.mean_path_error

    @property
    def max_angle_error(self) -> float | None:
        return self.errors.max_angle_error


@dataclass
class SynthesisResult:
    """Everything :func:`synthesize` found, best linkage first.

    Attributes
    ----------
    problem : Problem
    case : Case
        The problem's cell of Table 1.
    orientation_sets : list of OrientationSet
    dyads : list of Dyad
        All dyads, in the problem's coordinates.
    dyad_sets : list of int
        Orientation set of each dyad.
    linkages : list of Linkage
        Sorted best first.
    notes : list of str
        What was dropped or could not be done, and why.
    frame : Frame
        The computation's coordinates (centred on the positions, unit RMS radius).
    refinement : Refinement
        What the refinement carries between its stages (empty for a plain solve).
    dyad_roles : list of str
        Of each dyad: "mic" (an input dyad fitted to carry the MIC, :mod:`linkage_lab.input_link`;
        a refined linkage's own only where it keeps every given MIC; the JSON's role is "input" where a
        linkage it drives misses part of it, :func:`linkage_lab.io.result_to_dict`),
        "input" or "output" (fitted with the constraints that bind that dyad) or
        "both" (fitted with every constraint: either dyad of a pair).
    rank_by : str
        "quality" or "error": the key the linkages are sorted by (:func:`rank_key`).

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> from linkage_lab.synthesis import synthesize
    >>> rng = np.random.default_rng(2)
    >>> result = synthesize(sample_problem(random_grashof_fourbar(rng), 3, 5, rng))
    >>> result.best is result.linkages[0], len(result.dyads) == len(result.dyad_sets)
    (True, True)
    >>> sorted(result.to_dict())[:3]
    ['case', 'dyads', 'linkages']
    """

    problem: Problem
    case: Case
    orientation_sets: list[OrientationSet]
    dyads: list[Dyad]
    dyad_sets: list[int]
    linkages: list[Linkage]
    notes: list[str] = field(default_factory=list)
    frame: Frame | None = None
    refinement: Refinement = field(default_factory=Refinement)
    dyad_roles: list[str] = field(default_factory=list)
    rank_by: str = "quality"

    @property
    def best(self) -> Linkage | None:
        return self.linkages[0] if self.linkages else None

    @property
    def best_set(self) -> int:
        return self.best.orientation_set if self.best else 0

    @property
    def orientations(self) -> np.ndarray:
        """One angle per position, of the best linkage's orientation set."""
        return self.orientation_sets[self.best_set].orientations

    def to_dict(self) -> dict:
        """The result as plain JSON data (:func:`linkage_lab.io.result_to_dict`).

        Returns
        -------
        dict

        Examples
        --------
        >>> from linkage_lab import load_problem, synthesize
        >>> result = synthesize(load_problem("data/examples/example2.json"))
        >>> data = result.to_dict()
        >>> sorted(data)
        ['case', 'dyads', 'linkages', 'name', 'notes', 'orientation_sets', 'orientations', 'rank_by']
        >>> len(data["linkages"]), data["linkages"][0]["grashof"]
        (9, 'crank-rocker')
        """
        return result_to_dict(self)


TIE = 1e-9  # scores (dimensionless) closer than this rank by geometry, not by rounding noise
#: The rankings: "quality" (the design score of :mod:`linkage_lab.quality`) and "error" (:func:`score`).
RANK_BY = ("quality", "error")


def rank_key(linkage: Linkage, rank_by: str = "quality", *, given: tuple[str, ...]) -> tuple:
    """The sort key of a linkage: defect-free first, then keeping every given MIC, then by its score.

    Defect-free: no circuit, branch or order defect (:mod:`linkage_lab.defects`); keeping every
    given MIC: :func:`keeps_mic`. Why the MIC after the defects: a linkage with a defect does not
    do the task (it cannot run through the positions in order on one circuit, driven by its
    crank), whatever it keeps; a defect-free linkage that misses a MIC does the task, with its
    input elsewhere than the designer put it (a crank MIC: its circuit never points the crank at
    the MIC's direction at position 1). Of two linkages that do the task, the one keeping the
    designer's MIC comes first however much better the other fits: the MIC is a requirement, the
    score a measure. :func:`linkage_lab.lost_mic.note_lost_mic` says where the best misses one.

    Parameters
    ----------
    linkage : Linkage
    rank_by : str
        "quality": by the design score ``linkage.quality.score`` (errors, worst
        transmission angle and size, :mod:`linkage_lab.quality`); "error": by
        :func:`score` alone (the paper's errors).
    given : tuple of str
        The MIC the problem gives (:func:`linkage_lab.input_link.given_mic` of its
        ``mixed_constraints``; ``()`` without).

    Returns
    -------
    tuple (bool, bool, float)
        Whether the linkage has a defect, whether it misses a given MIC, and its score.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> rank_key(SimpleNamespace(defects=None, score=0.5, mic=(), quality=SimpleNamespace(score=0.7)), given=())
    (False, False, 0.7)

    A linkage whose crank cannot point at the crank MIC's direction ranks after one that keeps it:

    >>> lost = SimpleNamespace(defects=None, score=0.1, mic=("fixed_pivot",))
    >>> kept = SimpleNamespace(defects=None, score=0.3, mic=("fixed_pivot", "crank"))
    >>> rank_key(kept, "error", given=("fixed_pivot", "crank")), rank_key(lost, "error", given=("fixed_pivot", "crank"))
    ((False, False, 0.3), (False, True, 0.1))
    """
    return (has_defect(linkage.defects), not keeps_mic(linkage, given), _ranking_score(linkage, rank_by))


def keeps_mic(linkage: Linkage, given: tuple[str, ...]) -> bool:
    """Whether a linkage carries every MIC given (its ``mic`` holds each of ``given``).

    Parameters
    ----------
    linkage : Linkage
    given : tuple of str
        Out of "fixed_pivot", "crank", "coupler" (:func:`linkage_lab.input_link.given_mic`).

    Returns
    -------
    bool
        True without a MIC given.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> link = SimpleNamespace(mic=("fixed_pivot",))
    >>> keeps_mic(link, ("fixed_pivot",)), keeps_mic(link, ("fixed_pivot", "crank")), keeps_mic(link, ())
    (True, False, True)
    """
    return set(given) <= set(linkage.mic)


def has_defect(defects: Defects | None) -> bool:
    """Whether a linkage's defects (None: not checked) rank it after the defect-free ones.

    Parameters
    ----------
    defects : Defects or None

    Returns
    -------
    bool

    Examples
    --------
    >>> has_defect(None)
    False
    """
    return defects is not None and not defects.defect_free


def _ranking_score(linkage: Linkage, rank_by: str) -> float:
    return linkage.quality.score if rank_by == "quality" else linkage.score


def assess(linkage: Linkage, extent: float) -> Linkage:
    """The linkage with its design quality (:func:`linkage_lab.quality.assess_fourbar`) on a task of ``extent``
    (:func:`linkage_lab.quality.task_extent`); a linkage that has it already is returned as it is.

    Parameters
    ----------
    linkage : Linkage
    extent : float
        The task's extent, in the problem's units.

    Returns
    -------
    Linkage
        A copy with ``quality`` set, or ``linkage`` itself.

    Examples
    --------
    The quality synthesize gives Example 2's best linkage, found again from its
    error score, transmission angle and size:

    >>> from dataclasses import replace
    >>> from linkage_lab import load_problem, synthesize
    >>> from linkage_lab.quality import task_extent
    >>> problem = load_problem("data/examples/example2.json")
    >>> best = synthesize(problem).best
    >>> again = assess(replace(best, quality=None), task_extent(problem.z))
    >>> again.quality == best.quality, round(again.quality.score, 4)
    (True, 0.0716)
    """
    if linkage.quality is not None:
        return linkage
    mu = linkage.defects.transmission_angle if linkage.defects is not None else None
    return replace(linkage, quality=assess_fourbar(linkage.fourbar, linkage.score, mu, extent))


def rank_linkages(linkages: list[Linkage], problem: Problem, frame: Frame, notes: list[str],
                  rank_by: str = "quality", extent: float | None = None) -> list[Linkage]:
    """Linkages best first, independent of the problem's coordinates.

    Sorted by the design score (``rank_by="quality"``: the errors, the worst
    transmission angle and the size, :mod:`linkage_lab.quality`) or by
    :func:`score` alone (``"error"``: mean path error / RMS radius + max angle
    error, both dimensionless). Exact syntheses leave scores that differ only
    by rounding, so scores within ``TIE`` of each other are ordered by the
    linkage's geometry seen from position 1, with the direction of the first
    chord as x axis and the RMS radius as unit: the same under any translation,
    rotation and scaling of the problem. Linkages with a non-finite error are
    dropped with a note. Defect-free linkages (:mod:`linkage_lab.defects`) come
    first, then within each of the two kinds those that keep every given MIC
    (:func:`rank_key` says why in that order), each tier ranked so.
    Degenerate linkages (two dyads sharing a pivot,
    :func:`linkage_lab.quality.is_degenerate`) are dropped with a note. A
    linkage without its quality is replaced by a
    copy with it (:func:`assess`); whoever tells linkages by identity gives
    them their quality when making them.

    Parameters
    ----------
    linkages : list of Linkage
        In any order; sorted in place by score within each kind.
    problem : Problem
        The problem they solve (its positions give the view of the ties).
    frame : Frame
        The computation's coordinates of the problem (its RMS radius is the unit).
    notes : list of str
        Where a note on dropped linkages is appended.
    rank_by : str
        "quality" or "error" (:func:`rank_key`).
    extent : float, optional
        The task's extent, :func:`~linkage_lab.quality.task_extent` of the
        problem's positions, where the caller has it already.

    Returns
    -------
    list of Linkage
        Best first.

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> from linkage_lab.synthesis import synthesize
    >>> rng = np.random.default_rng(2)
    >>> result = synthesize(sample_problem(random_grashof_fourbar(rng), 3, 5, rng))
    >>> again = rank_linkages(result.linkages[::-1], result.problem, result.frame, [])
    >>> [l.score for l in again] == [l.score for l in result.linkages]
    True
    """
    if rank_by not in RANK_BY:
        raise ValueError(f"rank_by is {rank_by!r}: give 'quality' or 'error'")
    extent = task_extent(problem.z) if extent is None else extent
    kept = [l for l in linkages if not is_degenerate(l.fourbar, extent)]
    if len(kept) < len(linkages):  # the synthesis never pairs them; a refinement may have collapsed a link
        notes.append(f"dropped {plural(len(linkages) - len(kept), 'linkage')} with two dyads sharing a pivot or a "
                     f"link shorter than {SHORT_LINK:g} of the task's extent")
    linkages = [assess(l, extent) for l in kept]
    # path errors are distances (>= 0): one that is not finite makes their mean, so the score, not finite
    finite = [l for l in linkages if math.isfinite(l.score)]
    if len(finite) < len(linkages):
        notes.append(f"dropped {plural(len(linkages) - len(finite), 'linkage')} whose errors are not finite "
                     "(the coupler curve could not be traced)")
    z = problem.z
    turn = np.exp(-1j * np.angle(z[1] - z[0])) / frame.scale if len(z) > 1 else 1 / frame.scale

    def shape(l: Linkage) -> tuple:
        conf = l.configuration
        pts = [*conf["fixed"], *conf["moving"]]
        w = [(p - z[0]) * turn if p is not None else 0j for p in pts]
        return tuple(round(float(v), 6) for c in w for v in (c.real, c.imag))

    def by_shape(group: list[Linkage]) -> list[Linkage]:
        return sorted(group, key=shape) if len(group) > 1 else group

    def ranked(ls: list[Linkage]) -> list[Linkage]:
        ls.sort(key=lambda l: _ranking_score(l, rank_by))
        out: list[Linkage] = []
        group: list[Linkage] = []
        for l in ls:
            if group and _ranking_score(l, rank_by) - _ranking_score(group[-1], rank_by) > TIE:
                out += by_shape(group)
                group = []
            group.append(l)
        return out + by_shape(group)

    given = given_mic(problem.mixed_constraints)
    tiers = [rank_key(l, rank_by, given=given)[:2] for l in finite]  # (has a defect, misses a MIC)
    return [l for tier in sorted(set(tiers)) for l in ranked([l for l, t in zip(finite, tiers) if t == tier])]



