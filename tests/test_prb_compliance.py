"""The compliance hinge model: conventions, a closed-form cantilever, and its limit, the PRB."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import flexdyn.prb.assembly as assembly
from flexdyn import hinges, prb
from flexdyn.mechanism import load_example
from flexdyn.prb.elements import compliance_element


def _to_centre(C_end: np.ndarray, length: float) -> np.ndarray:
    """Compliance of a point at the neck centre (l/2 back from the free end, rigid with it)."""
    T = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -length / 2, 1.0]])   # loads at centre -> at end
    return T.T @ C_end @ T


def test_symmetric_hinge_is_decoupled_at_its_centre():
    """Checks that flexdyn.hinges and the element agree on the sign of the coupling term."""
    p = hinges.make_profile("circular", R=4.7e-3, t=0.6e-3)
    C = hinges.compliance(p, E=205e9, b=10e-3, nu=0.29).matrix
    Cc = _to_centre(np.asarray(C), p.length)
    assert abs(Cc[1, 2]) <= 1e-9 * np.sqrt(Cc[1, 1] * Cc[2, 2])


def test_single_hinge_lever_tip_compliance_closed_form():
    mech = load_example("single-hinge-lever", hinge_model="compliance")
    hinge = mech.hinges[0]
    model = prb.build(mech)
    C = np.asarray(hinges.compliance(hinge.profile, E=mech.material.E, b=mech.thickness, nu=mech.material.nu,
                                     model=hinge.model).matrix)
    d = mech.port("tip").at[0] - (hinge.at[0] + hinge.profile.length / 2)     # free end to the tip
    expected = C[1, 1] + 2 * d * C[1, 2] + d**2 * C[2, 2]
    assert 1 / prb.static(model, input_port="tip").port_stiffness["tip"] == pytest.approx(expected, rel=1e-10)


def test_compliance_model_tends_to_the_prb(monkeypatch):
    mech = load_example("lever-1-3")
    f_prb = prb.modal(prb.build(mech, hinge_model="prb")).frequencies[0]
    k_prb = prb.static(prb.build(mech, hinge_model="prb")).port_stiffness["output"]
    original = assembly.hinge_compliance
    gaps = []
    for eps in (1.0, 1e-2, 1e-4):
        def stiffer(hinge, mechanism, eps=eps):
            C, length, model = original(hinge, mechanism)
            D = np.diag([np.sqrt(eps), np.sqrt(eps), 1.0])
            Cc = D @ _to_centre(C, length) @ D          # translations at the centre eps times as compliant
            Tinv = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, length / 2, 1.0]])
            return Tinv.T @ Cc @ Tinv, length, model
        monkeypatch.setattr(assembly, "hinge_compliance", stiffer)
        model = prb.build(mech, hinge_model="compliance")
        f = prb.modal(model).frequencies[0]
        k = prb.static(model).port_stiffness["output"]
        assert f < f_prb and k < k_prb        # extra flexibility lowers both (Rayleigh quotient)
        gaps.append((f_prb - f) / f_prb)
    # The gap closes in proportion to the translational compliance: 100x less each step (allow 2x slack).
    assert gaps[0] > 1e-3
    assert gaps[1] < gaps[0] / 50 and gaps[2] < gaps[1] / 50
    assert gaps[2] < 1e-6


@settings(max_examples=25, deadline=None)
@given(axis=st.floats(-np.pi, np.pi), length=st.floats(1e-3, 2e-2),
       centre=st.tuples(st.floats(-0.1, 0.1), st.floats(-0.1, 0.1)),
       ref_a=st.tuples(st.floats(-0.1, 0.1), st.floats(-0.1, 0.1)),
       ref_b=st.tuples(st.floats(-0.1, 0.1), st.floats(-0.1, 0.1)),
       seed=st.integers(0, 2**31 - 1))
def test_element_leaves_rigid_motions_free(axis, length, centre, ref_a, ref_b, seed):
    """Any compliance matrix, any placement: a rigid motion of the two bodies together stores no energy."""
    rng = np.random.default_rng(seed)
    L = rng.normal(size=(3, 3))
    C = L @ L.T + 0.1 * np.eye(3)
    ref_a, ref_b, centre = (np.array(v) for v in (ref_a, ref_b, centre))
    D, K_e = compliance_element(C, length, axis, centre, ref_a, ref_b)
    K = D.T @ K_e @ D
    u, phi = rng.normal(size=2), rng.normal()
    # Body coordinates of the rigid motion: translation u plus rotation phi about the origin.
    rigid = np.concatenate([u + phi * np.array([-ref_a[1], ref_a[0]]), [phi],
                            u + phi * np.array([-ref_b[1], ref_b[0]]), [phi]])
    assert np.abs(K @ rigid).max() <= 1e-9 * np.abs(K).max() * np.abs(rigid).max()
    assert np.linalg.matrix_rank(K, tol=1e-9 * np.abs(K).max()) == 3
