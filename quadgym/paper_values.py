"""What Polet & Bertram (2019) report, as data: the values a reproduction is compared with.

Only values the paper states are here, each with the place it is stated (``where``) and the
paper's words (``quote``), so that a report can print them next to the measured ones. Two kinds:

* ``empirical``: dog data the paper compares with (Table 2, its text on [37], [40]);
* ``model``: the paper's own optimisation results (Results and discussion, figure captions).

Curves the paper only draws (Fig 3-10 traces, the empirical duty factor and phase offsets of
[40] in Fig 8) are not numbers in the text and are not reproduced. Phase lags and duty factors
are fractions of the stride, speeds U'_H = U / sqrt(g l_Hmax) (Eq 28), costs of transport J_tot
per weight and distance (Eq 19), coefficients c'_1D as in ``quadgym.morphology``.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "COST_OF_TRANSPORT",
    "COST_SPEED",
    "DALMATIAN_MODEL",
    "FIG5_MODEL",
    "FIG6",
    "FIG9_CLUSTERS",
    "FORCE_RATE_SHARE",
    "SPEED_SWEEP",
    "TABLE2",
    "TABLE2_WHERE",
    "Stated",
    "Table2Case",
    "fig9_clusters_near",
    "force_rate_share_at",
    "speed_statements",
]


@dataclass(frozen=True)
class Stated:
    """One value the paper states.

    Attributes:
        value: a number, a (low, high) range, points (tuples of [HL, PL, FL]) or a gait class
            name (:mod:`quadgym.gait` names).
        where: where the paper states it (section and paragraph, table or figure caption).
        quote: the paper's words.
        kind: "model" (the paper's optimisation) or "empirical" (the dog data it compares with).
    """

    value: float | tuple | str
    where: str
    quote: str
    kind: str = "model"

    def text(self, digits: int = 3) -> str:
        """The value as report text: ``0.25``, ``0.65-0.7``, ``singlefoot``, and points (Fig 9
        clusters) as ``[0.5, 0.25, 0.5] and [0.5, 0.75, 0.5]``."""
        if isinstance(self.value, tuple) and isinstance(self.value[0], tuple):
            points = ("[" + ", ".join(f"{v:.{digits}g}" for v in p) + "]" for p in self.value)
            return " and ".join(points)
        if isinstance(self.value, tuple):
            return "-".join(f"{v:.{digits}g}" for v in self.value)
        if isinstance(self.value, float):
            return f"{self.value:.{digits}g}"
        return str(self.value)


# -- Table 2: the empirical gait of each test case ---------------------------------------------
@dataclass(frozen=True)
class Table2Case:
    """A Table 2 column's measured gait (the model's inputs are in ``quadgym.morphology``).

    Attributes:
        source: the paper's reference number for the column's main source.
        classification: Table 2's "Gait classification", as printed.
        gait: the same as a Hildebrand class name of :func:`quadgym.gait.classify_gait`.
        pair_lag: PL, fraction of the stride.
        duty_hind, duty_fore: DFh and DFf, mean duty factor of the hind and forelimbs.
    """

    source: str
    classification: str
    gait: str
    pair_lag: float
    duty_hind: float
    duty_fore: float


#: Where Table 2's measured gaits are printed.
TABLE2_WHERE = "Table 2 (rows Gait classification, PL, DFh, DFf)"


#: Table 2 columns [41], [37], [42]. The Malinois column [40] gives "Variable" gait and
#: "U'_H dependent" PL, DFh, DFf, so it has no entry.
TABLE2: dict[str, Table2Case] = {
    # Table 2, column [41]: "Walk in lateral couplets lateral sequence", PL 0.15, DFh 0.65, DFf 0.69
    "ridgeback_mix": Table2Case(
        "[41]", "Walk in lateral couplets lateral sequence", "lateral couplets", 0.15, 0.65, 0.69
    ),
    # Table 2, column [37]: "Walk in singlefoot lateral sequence", PL 0.20, DFh 0.61, DFf 0.67
    "dalmatian": Table2Case(
        "[37]", "Walk in singlefoot lateral sequence", "singlefoot", 0.20, 0.61, 0.67
    ),
    # Table 2, column [42]: "Running trot", PL 0.50, DFh 0.40, DFf 0.51
    "labrador": Table2Case("[42]", "Running trot", "trot", 0.50, 0.40, 0.51),
}


# -- Fig 3-4: the Dalmatian at several force-rate coefficients ---------------------------------
_FIT = 'Results, "Initial validation and fitting of rate cost"'

#: The paper's optimum of the Dalmatian case at every c'_1D it tried (Fig 3-4).
DALMATIAN_MODEL: dict[str, Stated] = {
    # Results, "Initial validation ...", paragraph "The simulation was run ...".
    "gait": Stated(
        "singlefoot",
        f'{_FIT}, paragraph "The simulation was run ..."',
        "The simulation spontaneously discovered a symmetrical singlefoot walk as "
        "cost-minimizing regardless of rate penalty",
    ),
    # Results, "Initial validation ...", paragraph "The simulation was run ...".
    "pair_lag": Stated(
        0.25,
        f'{_FIT}, paragraph "The simulation was run ..."',
        "with pair lags of approximately 0.25 (close to the empirical value of 0.20)",
    ),
    # Same section, "For all rate penalties ...", and Fig 3 caption (A).
    "grf_humps": Stated(
        2.0,
        f'{_FIT}, paragraph "For all rate penalties ..."; Fig 3A',
        "For all rate penalties, the simulation predicts a \u201cdouble-hump\u201d shape in "
        "ground reaction force to be optimal",
    ),
    # Same section, "Five multipliers ..." (Fig 4): the work-minimising limit.
    "duty_factor_low_penalty_limit": Stated(
        0.5,
        f'{_FIT}, paragraph "Five multipliers on rate penalties ..." (Fig 4)',
        "At the lowest rate penalties, duty factor and pair lag approach the work minimizing "
        "solutions of 0.5 and \u2248 0.25, respectively, for symmetrical walking [53]",
    ),
}

#: Force-rate share of J_tot at c'_1D (Results, paragraph "The cost of the force rate penalty
#: relative to cost of transport ...", after the Fig 3 caption).
FORCE_RATE_SHARE: dict[float, Stated] = {
    c1d: Stated(
        share,
        f'{_FIT}, paragraph "The cost of the force rate penalty ..." (after the Fig 3 caption)',
        "The cost of the force rate penalty relative to cost of transport increased from 12%, "
        "to 24% and finally 33% at c'_1D = 3 E-5, 3 E-3 and 1 E-2, respectively.",
    )
    for c1d, share in ((3e-5, 0.12), (3e-3, 0.24), (1e-2, 0.33))
}


def force_rate_share_at(c1d: float | None, rel: float = 1e-6) -> Stated | None:
    """The paper's force-rate share at ``c1d`` (relative match), ``None`` if it gives none."""
    if c1d is None:
        return None
    for value, stated in FORCE_RATE_SHARE.items():
        if abs(c1d - value) <= rel * value:
            return stated
    return None


# -- Fig 5: four test cases at c'_1D = 3e-3 ----------------------------------------------------
_FIG5 = (
    'Fig 5 caption; Results, "Detailed comparison to four test cases", paragraph "Four cases ..."'
)

#: The paper's optimum of each Table 2 case in Fig 5 (A: ridgeback_mix, B: dalmatian; C and D are
#: the same labrador optimum, compared with the empirical data of [42] and [48]).
FIG5_MODEL: dict[str, dict[str, Stated]] = {
    name: {
        # Fig 5 caption: "At slow speeds (A-B), the simulation discovers a singlefoot walking
        # gait, while at an intermediate speeds (C-D) it discovers trotting".
        "gait": Stated(
            gait,
            _FIG5,
            "At slow speeds (A-B), the simulation discovers a singlefoot walking gait, while "
            "at an intermediate speeds (C-D) it discovers trotting",
        ),
        # "Four cases ...": double-hump GRFs in the first two cases, single-hump in the others.
        "grf_humps": Stated(
            humps,
            _FIG5,
            "In the first two cases, the optimization correctly predicts a symmetrical, "
            "four-beat walking solution with double-hump ground reaction forces. In the third "
            "and fourth case, [...] a two-beat run with near-simultaneous fore-hind contact and "
            "single-hump GRFs.",
        ),
    }
    for name, gait, humps in (
        ("ridgeback_mix", "singlefoot", 2),
        ("dalmatian", "singlefoot", 2),
        ("labrador", "trot", 1),
    )
}
# "Four cases ...": the trots are grounded runs (in-phase potential and kinetic energy changes,
# no flight phase). The text states no energy exchange for the walks.
FIG5_MODEL["labrador"]["mechanics"] = Stated(
    "run",
    _FIG5,
    "The optimization also correctly predicts the gait to be a \u201cgrounded run\u201d [54], in "
    "the sense that it exhibits in-phase potential and kinetic energy changes, but no flight "
    "phase.",
)


# -- Fig 6: a sample of local optima at a walking and a running speed -------------------------
_SAMPLE = (
    'Results, "Detailed comparison to four test cases", paragraph "Fig 6 shows some examples ..."'
)
_FIG6_SPEEDS = (
    "At both a walking speed of U'_H = 0.39 (A-D) and running speed of U'_H = 1.1 (E-H), "
    "asymmetric (A,B,E,F) and symmetric gaits (C,D,G,H) are possible."
)
_FIG6_KINDS = (
    "some that look like patterns utilized by animals (Fig 6C, 6D, 6F\u20136H), and some that are "
    "not typical for quadrupeds (Fig 6A and 6B). The model also sometimes used fewer than four "
    "limbs (Fig 6E)."
)
_FIG6_BEST = (
    "Yet the pseudo-globally optimal gaits are readily identified as those utilized by dogs at "
    "those speeds (Fig 6D and 6H)"
)

#: Fig 6's sample of local optima (stick figures) at its two speeds, keyed ``"walking"`` (panels
#: A-D) and ``"running"`` (E-H): the speed U'_H, which panels are asymmetrical and symmetrical,
#: what the text says of their kinds, and which is the pseudo-global optimum. The caption names
#: no morphology.
FIG6: dict[str, dict[str, Stated]] = {
    role: {
        # Fig 6 caption: "At both a walking speed of U'_H = 0.39 (A-D) and running speed ...".
        "speed": Stated(speed, "Fig 6 caption", _FIG6_SPEEDS),
        # Same sentence.
        "symmetry": Stated(symmetry, "Fig 6 caption", _FIG6_SPEEDS),
        # Results, paragraph "Fig 6 shows some examples ...".
        "kinds": Stated(kinds, _SAMPLE, _FIG6_KINDS),
        # Same paragraph.
        "best": Stated(best, _SAMPLE, _FIG6_BEST),
    }
    for role, speed, symmetry, kinds, best in (
        (
            "walking",
            0.39,
            "A, B asymmetrical; C, D symmetrical",
            "C, D like the gaits of animals; A, B not typical for quadrupeds",
            "D, the gait dogs use at this speed",
        ),
        (
            "running",
            1.1,
            "E, F asymmetrical; G, H symmetrical",
            "F-H like the gaits of animals; E uses fewer than four limbs",
            "H, the gait dogs use at this speed",
        ),
    )
}


# -- Fig 8-10: the Belgian Malinois over speed -------------------------------------------------
_KIN = 'Results, "Comparison to a large kinematic dataset", paragraph "The results of ..."'
_PHASE = 'Results, "Response of phase offset to speed", paragraph "Phase offset for each limb ..."'
_GALLOP = 'Results, paragraph "The difference in cost between galloping and trotting ..."'
_DEVIATION = 'Results, paragraph "However, some deviation from exact trotting ..."'
_CLUSTERS = 'Results, "Variability in local optima", paragraph "As speed increases, less ..."'
_SPREAD = 'Results, "Variability in local optima", paragraph "Why are solutions more variable ..."'

#: Speed-sweep statements (Fig 8), keyed by what they are about.
SPEED_SWEEP: dict[str, Stated] = {
    # Comparison to a large kinematic dataset, "The results of the simulations ...".
    "walk_trot_transition": Stated(
        (0.65, 0.7),
        f"{_KIN} (Fig 8B)",
        "The model predicts a sharp transition to a trotting gait between U'_H = 0.65 and 0.7",
    ),
    # Same sentence: the empirical transition point of [40] (S1 Fig).
    "empirical_walk_trot_transition": Stated(
        0.8,
        f"{_KIN} (S1 Fig)",
        "close to the empirical transition point of U'_H = 0.8 (S1 Fig)",
        "empirical",
    ),
    # Same paragraph.
    "empirical_trot_gallop_transition": Stated(
        1.9,
        f"{_KIN} (S1 Fig)",
        "even well past the natural trot-gallop transition of U'_H = 1.9 (S1 Fig)",
        "empirical",
    ),
    # Same paragraph; repeated in "Response of optimal duty factor to speed".
    "slow_duty_factor": Stated(
        0.6,
        f"{_KIN} (Fig 8A)",
        "For U'_H < 0.5, the predicted duty factor is almost constant at approximately 0.6.",
    ),
    # Response of phase offset to speed, "Phase offset for each limb ...".
    "slow_pair_lag": Stated(
        (0.23, 0.27),
        f"{_PHASE} (Fig 8B)",
        "At low speeds, the model predicts a fore-hind phase difference (pair lag) between "
        "0.23 and 0.27",
    ),
    # Same paragraph: mean of [40]; its standard deviation is the next entry.
    "empirical_walk_pair_lag": Stated(
        0.16,
        _PHASE,
        "The empirical pair lag for walking of 0.16 \u00b1 0.05 (mean \u00b1 standard deviation)",
        "empirical",
    ),
    "empirical_walk_pair_lag_sd": Stated(
        0.05,
        _PHASE,
        "The empirical pair lag for walking of 0.16 \u00b1 0.05 (mean \u00b1 standard deviation)",
        "empirical",
    ),
    # Same paragraph.
    "symmetric_trot": Stated(
        (0.7, 1.15),
        _PHASE,
        "For 0.7 \u2264 U'_H \u2264 1.15, the optimal solution is a symmetric trot, with "
        "closely-associated fore-hind contacts.",
    ),
    # Same paragraph.
    "pair_dissociation": Stated(
        (0.05, 0.11),
        _PHASE,
        "Above U'_H = 1.2, the fore-hind contact becomes dissociated, with forelimbs leading or "
        "lagging associated hindlimbs by 0.05 to 0.11 T.",
    ),
    # Same paragraph (Fig 8C).
    "asymmetric_from": Stated(
        2.5,
        f"{_PHASE} (Fig 8C)",
        "For U'_H \u2265 2.5, the gait becomes somewhat asymmetrical",
    ),
    # "However, some deviation from exact trotting ...".
    "clear_singlefoot_below": Stated(
        0.65,
        _DEVIATION,
        "a clear singlefoot contact pattern was observed for U'_H < 0.65",
    ),
    # Same sentence.
    "clear_trot": Stated(
        (0.65, 1.2),
        _DEVIATION,
        "a clear trotting pattern emerged for 0.65 < U'_H < 1.2",
    ),
}

#: Speed of the paper's one stated pair of costs (see ``COST_OF_TRANSPORT``).
COST_SPEED = 2.8

#: Cost of transport statements (Fig 10 and the gallop comparison).
COST_OF_TRANSPORT: dict[str, Stated] = {
    # "The difference in cost between galloping and trotting ...".
    "trot_at_2.8": Stated(
        0.56,
        _GALLOP,
        "at U'_H = 2.8 the model spontaneously discovered a galloping solution with CoT = 0.58, "
        "only 3% higher cost than the optimal trotting solution at the same speed (CoT = 0.56)",
    ),
    # Same sentence: a local optimum, not the pseudo-global one.
    "gallop_at_2.8": Stated(
        0.58,
        _GALLOP,
        "a galloping solution with CoT = 0.58, only 3% higher cost than the optimal trotting "
        "solution",
    ),
    # Variability in local optima, "Why are solutions more variable ..." (Fig 10A).
    "increases_with_speed": Stated(
        "minimum and median increase with speed",
        f"{_SPREAD} (Fig 10A)",
        "minimum and median cost always increases with speed",
    ),
    # Fig 10 caption (A).
    "skewed": Stated(
        "median close to the minimum",
        "Fig 10 caption (A)",
        "The distribution of costs is heavily skewed, as indicated by the median value "
        "approaching the minimum at all speeds.",
    ),
}

#: Clusters of local optima in [HL, PL, FL] space, untransformed (Fig 9), keyed by the speed
#: the text gives (for the slow row it writes both U'_H ~ 0.4 and U'_H = 0.38).
FIG9_CLUSTERS: dict[float, Stated] = {
    # Variability in local optima, "As speed increases, less solution clustering ...".
    0.4: Stated(
        ((0.5, 0.25, 0.5), (0.5, 0.75, 0.5)),
        f"{_CLUSTERS} (Fig 9)",
        "At a slow speed (U'_H \u2248 0.4), only two clusters emerge, at [0.5, 0.25, 0.5] and "
        "[0.5, 0.75, 0.5], representing symmetrical singlefoot walking (lateral or diagonal "
        "sequence, respectively [9]).",
    ),
    # Same paragraph.
    1.2: Stated(
        ((0.5, 0.5, 0.5), (0.5, 0.0, 0.5)),
        f"{_CLUSTERS} (Fig 9)",
        "At a higher speed (U'_H \u2248 1.2), clustering becomes less pronounced, but two "
        "clusters emerge; one at [0.5, 0.5, 0.5] (symmetrical trotting) and another at "
        "[0.5, 0, 0.5] (symmetrical pacing).",
    ),
}


def speed_statements(speed: float) -> dict[str, Stated]:
    """The paper's statements about the optimum at ``speed`` (U'_H), keyed by quantity.

    Keys, each only where the paper states it for that speed: ``"gait"`` (singlefoot below
    0.65, trot in (0.65, 1.2)), ``"duty_factor"`` (about 0.6 below 0.5), ``"pair_lag"``
    (0.23-0.27 at "low speeds", taken as the clear-singlefoot range below 0.65) and
    ``"cost_of_transport"`` (0.56 at 2.8).
    """
    s = SPEED_SWEEP
    out: dict[str, Stated] = {}
    singlefoot, trot = s["clear_singlefoot_below"], s["clear_trot"]
    if speed < singlefoot.value:
        out["gait"] = Stated("singlefoot", singlefoot.where, singlefoot.quote)
        out["pair_lag"] = s["slow_pair_lag"]
    elif trot.value[0] < speed < trot.value[1]:
        out["gait"] = Stated("trot", trot.where, trot.quote)
    if speed < 0.5:
        out["duty_factor"] = s["slow_duty_factor"]
    if abs(speed - COST_SPEED) < 1e-9:
        out["cost_of_transport"] = COST_OF_TRANSPORT["trot_at_2.8"]
    return out


def fig9_clusters_near(speed: float | None, tolerance: float = 0.05) -> list[Stated]:
    """The Fig 9 cluster statements for speeds within ``tolerance`` of ``speed`` (U'_H)."""
    if speed is None:
        return []
    return [s for v, s in FIG9_CLUSTERS.items() if abs(speed - v) <= tolerance]
