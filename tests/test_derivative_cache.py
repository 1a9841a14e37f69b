"""The on-disk cache of the NLP's derivative functions: same solver, built once per machine."""

import casadi as ca
import numpy as np
import pytest

from quadgym import preset
from quadgym.optim.derivative_cache import cache_folder, derivative_functions
from quadgym.optim.guess import random_guess
from quadgym.optim.solve import SolverSettings, solve_stride
from quadgym.optim.transcription import Bounds, NLPStructure, build_nlp

TINY = NLPStructure(3)


def _entries(folder):
    return sorted(p.name for p in folder.glob("*.bin"))


def test_folder_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("QUADGYM_CACHE", str(tmp_path))
    assert cache_folder() == tmp_path
    monkeypatch.setenv("QUADGYM_CACHE", "off")
    assert cache_folder() is None
    monkeypatch.delenv("QUADGYM_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache_folder() == tmp_path / "quadgym"


def test_an_entry_is_written_once_and_read_back_equal(monkeypatch, tmp_path):
    monkeypatch.setenv("QUADGYM_CACHE", str(tmp_path))
    nlp = build_nlp(TINY).nlp
    computed = derivative_functions(nlp, "tiny")
    (entry,) = _entries(tmp_path)
    assert entry.startswith("tiny-casadi")
    read = derivative_functions(nlp, "tiny")
    assert _entries(tmp_path) == [entry]
    assert set(read) == set(computed) and "nlp_jac_g" in read
    rng = np.random.default_rng(0)
    x, p = rng.uniform(size=nlp["x"].numel()), rng.uniform(size=nlp["p"].numel())
    for a, b in zip(read["nlp_jac_g"](x, p), computed["nlp_jac_g"](x, p), strict=True):
        np.testing.assert_array_equal(a.full(), b.full())


def test_a_changed_nlp_gets_its_own_entry_and_a_broken_one_is_rebuilt(monkeypatch, tmp_path):
    monkeypatch.setenv("QUADGYM_CACHE", str(tmp_path))
    derivative_functions(build_nlp(TINY).nlp, "tiny")
    (first,) = _entries(tmp_path)
    derivative_functions(build_nlp(NLPStructure(4)).nlp, "tiny")
    assert len(_entries(tmp_path)) == 2  # same name, different NLP: keyed by the NLP itself
    (tmp_path / first).write_bytes(b"cut short")
    assert "nlp_jac_g" in derivative_functions(build_nlp(TINY).nlp, "tiny")
    assert (tmp_path / first).stat().st_size > 100


@pytest.mark.parametrize("merge", [False, True])
def test_the_derivatives_equal_those_nlpsol_derives_itself(monkeypatch, merge):
    """Same functions, layout and sparsity as IPOPT's own derivation, with or without merged
    common subexpressions; bit for bit but the Jacobian's dense (Eq 16) rows, differentiated
    apart, to rounding."""
    monkeypatch.setenv("QUADGYM_CACHE", "off")
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "1")  # should this solver be the process's first
    transcription = build_nlp(NLPStructure(4))
    nlp = transcription.nlp
    solver = ca.nlpsol("reference", "ipopt", nlp, {"print_time": False})
    ours = derivative_functions(nlp, "ignored", merge=merge)
    rng = np.random.default_rng(3)
    inputs = {
        "x": rng.uniform(size=nlp["x"].numel()),
        "p": rng.uniform(0.5, 1.5, size=nlp["p"].numel()),
        "lam_f": 0.7,
        "lam_g": rng.normal(size=nlp["g"].numel()),
    }
    symmetry = transcription.constraint_blocks["symmetry"][0]
    for name, function in ours.items():
        reference = solver.get_function(name)
        assert function.name_in() == reference.name_in()
        assert function.name_out() == reference.name_out()
        args = {k: v for k, v in inputs.items() if k in reference.name_in()}
        got, expected = function(**args), reference(**args)
        for out in reference.name_out():
            assert got[out].sparsity() == expected[out].sparsity(), (name, out)
            a, b = got[out].full(), expected[out].full()
            if out == "jac_g_x":
                np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-13)
                rows = np.abs(a - b).max(axis=1) > 0
                assert np.all(np.flatnonzero(rows) >= symmetry.start)
                assert np.all(np.flatnonzero(rows) < symmetry.stop)
            else:
                np.testing.assert_array_equal(a, b)


def test_merging_keeps_the_values_with_fewer_operations_in_an_entry_of_its_own(
    monkeypatch, tmp_path
):
    monkeypatch.setenv("QUADGYM_CACHE", str(tmp_path))
    nlp = build_nlp(NLPStructure(4)).nlp
    plain = derivative_functions(nlp, "n4")
    merged = derivative_functions(nlp, "n4", merge=True)
    entries = _entries(tmp_path)
    assert len(entries) == 2 and sum("-cse-" in entry for entry in entries) == 1
    rng = np.random.default_rng(5)
    x, p = rng.uniform(size=nlp["x"].numel()), rng.uniform(0.5, 1.5, size=nlp["p"].numel())
    assert merged["nlp_jac_g"].n_instructions() < 0.9 * plain["nlp_jac_g"].n_instructions()
    for a, b in zip(merged["nlp_jac_g"](x, p), plain["nlp_jac_g"](x, p), strict=True):
        np.testing.assert_array_equal(a.full(), b.full())


@pytest.mark.parametrize("setting", ["cache", "off"])
def test_solves_are_the_same_with_and_without_the_cache(monkeypatch, tmp_path, setting):
    """A solver made from cached derivatives follows the same iterates as a fresh one."""
    p = preset("labrador")
    m, c = p.morphology, p.condition()
    settings = SolverSettings().with_mesh((4, 4, 4, 6))
    rng = np.random.default_rng(1)
    guess = random_guess(rng, c.stride_length, (m.hind_leg_length, m.fore_leg_length), Bounds())
    monkeypatch.setenv("QUADGYM_CACHE", "off")
    build_nlp.cache_clear()
    reference = solve_stride(m, c, guess, settings)
    monkeypatch.setenv("QUADGYM_CACHE", str(tmp_path) if setting == "cache" else "off")
    for _ in range(2):  # the second time from the entries the first wrote
        build_nlp.cache_clear()
        again = solve_stride(m, c, guess, settings)
        assert [r.iterations for r in again.reports] == [r.iterations for r in reference.reports]
        np.testing.assert_array_equal(again.stride.states, reference.stride.states)
    build_nlp.cache_clear()
