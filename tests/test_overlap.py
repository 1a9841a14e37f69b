"""A limb loaded through both footholds at once: rejected, never merged, costed per contact,
and bounded in the NLP by Eq 8 with its hand-over term, F'_T (integral F'_L + F'_L) <= s_b
(deviation 13)."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from quadgym import Condition, Morphology, cost_of_transport
from quadgym.optim.equations import N_TRUNK, PAIRS
from quadgym.optim.job import Job, store_solution
from quadgym.optim.solution_file import load_stride, load_trajectory, read_metadata
from quadgym.optim.solve import (
    FINE_STAGES,
    StageReport,
    StrideSolution,
    parameter_vector,
    refine,
)
from quadgym.optim.store import ResultStore
from quadgym.optim.stride_trajectory import (
    ContactOverlapError,
    contact_overlap,
    contact_trajectories,
    stride_cost,
    to_trajectory,
)
from quadgym.optim.transcription import NLPStructure, build_nlp, control_rows
from quadgym.optim.validate import Tolerances, validate

DATA = Path(__file__).parent / "data"


def _solution(stride, morphology, condition) -> StrideSolution:
    structure = NLPStructure(len(stride.widths), stride.degree)
    parameters = parameter_vector(morphology, condition, FINE_STAGES[-1], stride.widths)
    report = StageReport(4, len(stride.widths), "Solve_Succeeded", True, 1, 0.0, 0.0)
    return StrideSolution(stride, structure, parameters, [report])


@pytest.fixture(scope="module")
def walk():
    """The stored Dalmatian singlefoot optimum (valid, no overlap) and its problem."""
    path = DATA / "dalmatian_singlefoot.npz"
    meta = read_metadata(path)
    morphology, condition = Morphology(**meta["morphology"]), Condition(**meta["condition"])
    return _solution(load_stride(path), morphology, condition), morphology, condition


def _overlapping(solution: StrideSolution, pair: int = 0, load: float = 0.1):
    """``solution`` with one limb's trailing contact pushing ``load`` [m g] more until its
    leading contact touches down, then handing over to it within 0.04 T (linear ramps, force
    rates to match): both footholds loaded at once, their rates of opposite sign."""
    stride = solution.stride
    trail, lead = PAIRS[pair]
    t = stride.state_times
    rows_force = N_TRUNK + np.array([trail, lead])
    on = t[np.argmax(stride.states[rows_force[1]] > 0.05)]
    shape = np.interp(t, [on - 0.12, on - 0.1, on, on + 0.04], [0, 1, 1, 0], left=0, right=0)
    rate = np.gradient(shape, t)
    states, controls = stride.states.copy(), stride.controls.copy()
    states[rows_force[0]] += load * shape
    controls[trail] += load * rate[1:]
    return replace(solution, stride=replace(stride, states=states, controls=controls))


def test_a_clean_optimum_has_no_overlap_and_its_cost_matches_the_nlp(walk):
    solution, m, c = walk
    validity = validate(solution, m, c)
    assert validity.valid, validity.reasons
    assert validity.overlap < 1e-6
    # Per-contact J_tot on the dense sampling against the NLP's own Radau quadrature.
    assert validity.cost.total == pytest.approx(validity.nlp_cost, rel=1e-3)
    # With no overlap the one-foot-per-limb trajectory costs the same as the seven contacts.
    merged = cost_of_transport(to_trajectory(solution.stride, m, c), distance=c.stride_length)
    assert merged.total == pytest.approx(validity.cost.total, rel=1e-6)


def test_two_loaded_footholds_are_rejected_and_not_merged(walk):
    solution, m, c = walk
    bad = _overlapping(solution)
    validity = validate(bad, m, c, Tolerances(mesh_error=1.0, constraint=1.0))
    assert 0.05 < validity.overlap < 0.1 + 1e-6  # min(F_T, F_L) in the hand-over
    assert not validity.valid
    assert "overlap" in [r.split(" ")[0] for r in validity.reasons]
    with pytest.raises(ContactOverlapError, match="both"):
        to_trajectory(bad.stride, m, c)
    # A lower load under the tolerance passes this check.
    assert validate(_overlapping(solution, load=5e-4), m, c).overlap < Tolerances().overlap


def test_cost_of_overlapping_contacts_is_summed_per_contact(walk):
    """Eq 18 sums F'dot^2 per contact: the trailing and leading rates of a hand-over must not
    cancel. Checked against a quadrature of the collocated controls written out here."""
    solution, m, c = walk
    bad = _overlapping(solution)
    stride = bad.stride
    nodes, weights = np.polynomial.legendre.leggauss(8)
    t = (stride.interval_starts[:-1, None] + stride.widths[:, None] * (nodes + 1) / 2).ravel()
    w = (stride.widths[:, None] * weights / 2).ravel()
    rates = stride.sample_controls(t)[:7]
    per_contact = c.force_rate_coefficient(m) * np.sum(w * rates**2) / c.stride_length
    trail, lead = PAIRS[0]
    merged_rates = np.delete(rates, lead, axis=0)
    merged_rates[trail] += rates[lead]
    merged = c.force_rate_coefficient(m) * np.sum(w * merged_rates**2) / c.stride_length
    cost = stride_cost(contact_trajectories(stride, m, c))
    assert cost.force_rate == pytest.approx(per_contact, rel=2e-3)
    assert merged < per_contact  # merging lets the hand-over's rates cancel


def test_an_overlapping_solve_is_stored_invalid_without_a_trajectory(walk, tmp_path):
    solution, m, c = walk
    job = Job(m, c, seed=3, store=str(tmp_path), tolerances=Tolerances(mesh_error=1.0))
    record = store_solution(job, ResultStore(job.store), _overlapping(solution), 0.0)
    assert not record.valid and record.gait is None
    assert record.validity.overlap > Tolerances().overlap
    assert [r.to_dict() for r in ResultStore(job.store).records()] == [record.to_dict()]
    path = ResultStore(job.store).solution_path(3)
    with pytest.raises(ValueError, match="holds no trajectory"):
        load_trajectory(path)
    assert load_stride(path).states.shape == solution.stride.states.shape


def test_contact_overlap_is_the_smaller_of_the_two_forces():
    forces = np.zeros((7, 5))
    forces[1] = [1, 1, 0.5, 0, 0]  # RH trailing
    forces[2] = [0, 0.2, 0.7, 1, 1]  # RH leading
    assert contact_overlap(forces) == pytest.approx(0.5)
    forces[0] = forces[2]  # the reference limb has one contact: never an overlap
    forces[1] = 0
    assert contact_overlap(forces) == 0.0


def test_the_relaxed_eq_8_rows_carry_the_hand_over_term(walk):
    """The relaxed Eq 8 rows of g are F'_T (integral F'_L + F'_L) - s_b at every Radau point,
    per two-contact limb, written out here from the stride's states and controls; validation
    still judges Eq 8 as printed, the integral alone."""
    solution, _, _ = walk
    bad = _overlapping(solution)
    transcription = build_nlp(bad.structure)
    stride = bad.stride
    w = transcription.pack(stride.states, stride.controls, stride.footfalls)
    g = np.array(transcription.functions["g"](w, bad.parameters)).ravel()
    rows, lower, upper = transcription.constraint_blocks["order"]
    forces = stride.states[N_TRUNK : N_TRUNK + 7, 1:]
    integrals = stride.states[N_TRUNK + 7 :, 1:]
    s_b = stride.controls[control_rows(True)["s_b"]]
    eq_8 = np.array([forces[trail] * integrals[i] for i, (trail, _) in enumerate(PAIRS)])
    hand_over = np.array([forces[trail] * forces[lead] for trail, lead in PAIRS])
    assert (lower, upper) == (-np.inf, 0.0)
    relaxed = g[rows].reshape(s_b.shape, order="F")
    np.testing.assert_allclose(relaxed, eq_8 + hand_over - s_b, atol=1e-12)
    assert np.max(hand_over) > 1e-3  # the constructed hand-over violates it
    assert np.max(eq_8 - s_b) < np.max(relaxed) / 2  # where Eq 8 alone is nearly met
    raw = transcription.functions["complementarity"](w=w, p=bad.parameters)
    np.testing.assert_allclose(np.array(raw["order"]), eq_8, atol=1e-12)


def test_a_re_solve_from_an_overlapping_optimum_hands_over_more_cleanly():
    """A Dalmatian multistart optimum of the formulation without the hand-over term
    (24 intervals) that pushes through both footholds of a limb at once (0.145 m g on each; a
    re-solve without the hand-over term keeps 0.138). Solved again on its mesh, the term cuts
    the overlap by more than a factor 3; it stays invalid (0.03 m g): the term is relaxed by
    s_b, as Eq 8 is, and the overlap is judged by validation."""
    path = DATA / "dalmatian_overlap.npz"
    meta = read_metadata(path)
    morphology, condition = Morphology(**meta["morphology"]), Condition(**meta["condition"])
    stride = load_stride(path)
    assert meta["validity"]["overlap"] == pytest.approx(0.145, abs=1e-3)
    solution = refine(stride, morphology, condition, len(stride.widths))
    validity = validate(solution, morphology, condition)
    assert validity.overlap < meta["validity"]["overlap"] / 3
