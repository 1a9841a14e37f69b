"""The Hessian of the Lagrangian summed from a compiled per-point Hessian, and its compilation."""

import casadi as ca
import numpy as np
import pytest

from quadgym.optim import compiled as compiled_module
from quadgym.optim import transcription
from quadgym.optim.compiled import compiled
from quadgym.optim.point_hessian import point_hessian
from quadgym.optim.transcription import NLPStructure, build_nlp, lagrangian_seeds


@pytest.mark.parametrize(
    "structure",
    [
        NLPStructure(3, relaxed=False),
        NLPStructure(4),
        NLPStructure(3, complementarity="equality", relaxed=False),
        NLPStructure(3, degree=2, complementarity="inequality"),
    ],
    ids=str,
)
@pytest.mark.parametrize("cache", ["compiled", "off"])
def test_the_summed_hessian_is_the_one_nlpsol_derives(monkeypatch, tmp_path, structure, cache):
    """Same sparsity and, to rounding, the same values as CasADi's own Hessian of the whole
    stride's Lagrangian, on a mesh of unequal widths and random multipliers."""
    monkeypatch.setenv("QUADGYM_CACHE", str(tmp_path) if cache == "compiled" else "off")
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "1")
    build_nlp.cache_clear()
    nlp = build_nlp(structure).nlp
    ours = build_nlp(structure).derivatives["nlp_hess_l"]
    assert (len(list(tmp_path.glob("*.so"))) == 1) == (cache == "compiled")
    reference = ca.nlpsol("reference", "ipopt", nlp, {"print_time": False})
    reference = reference.get_function("nlp_hess_l")
    rng = np.random.default_rng(2)
    for _ in range(3):
        args = {
            "x": rng.uniform(-1, 1, size=nlp["x"].numel()),
            "p": rng.uniform(0.2, 1.5, size=nlp["p"].numel()),
            "lam_f": rng.uniform(0.1, 2),
            "lam_g": rng.normal(size=nlp["g"].numel()),
        }
        got = ours(**args)["triu_hess_gamma_x_x"]
        expected = reference(**args)["triu_hess_gamma_x_x"]
        assert got.sparsity() == expected.sparsity()
        scale = np.abs(expected.nonzeros()).max()
        np.testing.assert_allclose(got.nonzeros(), expected.nonzeros(), rtol=0, atol=1e-13 * scale)
    build_nlp.cache_clear()


def _point(relaxed=True):
    structure = NLPStructure(2, relaxed=relaxed)
    point = build_nlp(structure).functions["dynamics"]
    return point_hessian(point, lagrangian_seeds(structure).name_out(), "test_point_hessian")


def _random_inputs(function, seed=0):
    rng = np.random.default_rng(seed)
    shapes = [function.sparsity_in(i).shape for i in range(function.n_in())]
    return [rng.uniform(0.2, 1.2, size=shape) for shape in shapes]


def test_compiled_values_are_the_interpreters_bit_for_bit(monkeypatch, tmp_path):
    monkeypatch.setenv("QUADGYM_CACHE", str(tmp_path))
    function = _point()
    fast = compiled(function)
    assert fast is not function and "external" in repr(fast).lower()
    (library,) = tmp_path.glob("test_point_hessian-casadi*.so")
    for seed in range(3):
        inputs = _random_inputs(function, seed)
        np.testing.assert_array_equal(fast(*inputs).full(), function(*inputs).full())


def test_a_compiled_library_is_loaded_not_compiled_again(monkeypatch, tmp_path):
    monkeypatch.setenv("QUADGYM_CACHE", str(tmp_path))
    function = _point()
    compiled(function)

    def no_compiler(*args, **kwargs):
        raise AssertionError("compiled again")

    monkeypatch.setattr(compiled_module.subprocess, "run", no_compiler)
    again = compiled(function)
    inputs = _random_inputs(function)
    np.testing.assert_array_equal(again(*inputs).full(), function(*inputs).full())
    assert not list(tmp_path.glob(".*"))  # no partial library left behind


def test_a_library_that_does_not_load_is_compiled_again(monkeypatch, tmp_path):
    monkeypatch.setenv("QUADGYM_CACHE", str(tmp_path))
    function = _point()
    compiled(function)
    (library,) = tmp_path.glob("*.so")
    library.write_bytes(b"cut short")
    again = compiled(function)
    inputs = _random_inputs(function)
    np.testing.assert_array_equal(again(*inputs).full(), function(*inputs).full())
    assert library.stat().st_size > 1000


def test_without_a_compiler_it_warns_and_interprets(monkeypatch, tmp_path):
    monkeypatch.setenv("QUADGYM_CACHE", str(tmp_path))
    monkeypatch.setenv("CC", str(tmp_path / "no-such-compiler"))
    monkeypatch.setattr(compiled_module, "_warned", set())
    function = _point(relaxed=False)
    with pytest.warns(RuntimeWarning, match="could not compile 'test_point_hessian'"):
        assert compiled(function) is function
    assert not list(tmp_path.iterdir())


def test_with_the_cache_off_nothing_is_compiled(monkeypatch):
    monkeypatch.setenv("QUADGYM_CACHE", "off")
    function = _point()
    assert compiled(function) is function


def test_the_seeds_refuse_terms_that_are_not_linear_in_the_point_outputs(monkeypatch):
    original = transcription._stride_terms

    def squared_periodicity(structure, X, out, P):
        costs, blocks = original(structure, X, out, P)
        return costs, [(n, e**2 if n == "periodic" else e, lo, hi) for n, e, lo, hi in blocks]

    monkeypatch.setattr(transcription, "_stride_terms", squared_periodicity)
    with pytest.raises(RuntimeError, match="no longer linear"):
        lagrangian_seeds(NLPStructure(2))
