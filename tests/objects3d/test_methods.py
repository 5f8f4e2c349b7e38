"""The normalization-method table: a method entered in ``METHODS`` alone reaches ``pose``, ``align``
(its fallback order and its hypotheses) and the CLI's ``--method`` choices; unknown names are input
errors that list the valid ones."""

from __future__ import annotations

import json

import numpy as np
import pytest

import invpose
from invpose.cli import main
from invpose.errors import InputError
from invpose.objects3d.align import align_moments
from invpose.objects3d import METHODS, NormalizationMethod, object_moments
from invpose.objects3d._hypotheses import candidates
from invpose.objects3d._methods import NormalForm, method_names
from invpose.rotations import angle_between, random_rotoreflection

#: The toy's normal form is the principal one turned by this fixed rotation (90 degrees about z).
G = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def _toy_form(moms, proper_only):
    nf = METHODS["principal"].normal_form(moms, proper_only)
    return NormalForm(nf.rotation @ G, nf.conditioning, nf.degenerate, nf.reason, {"toy": True})


def _toy_hypotheses(ma, mb):
    qa, qb = _toy_form(ma, True), _toy_form(mb, True)
    return [] if qa.degenerate or qb.degenerate else [("toy-start", qb.rotation @ qa.rotation.T)]


TOY = NormalizationMethod("toy", _toy_form, lambda moms: False, _toy_hypotheses,
                          "principal axes turned by 90 degrees (a test's toy)")
#: Always applies, always degenerate: "auto" must fall back along the table.
REFUSES = NormalizationMethod("refuses", lambda moms, proper: NormalForm(np.eye(3), 0.0, True, "the toy refuses"),
                              lambda moms: True, lambda ma, mb: [], "never determined (a test's toy)")


def _registered(*entries: tuple[NormalizationMethod, bool]):
    """Enter methods in the one table (first or last), in place so that every reader sees them;
    undo afterwards."""
    saved = dict(METHODS)
    first = {m.name: m for m, at_front in entries if at_front}
    last = {m.name: m for m, at_front in entries if not at_front}
    METHODS.clear()
    METHODS.update({**first, **saved, **last})
    yield
    METHODS.clear()
    METHODS.update(saved)
    assert method_names() == ("principal", "canterakis")


@pytest.fixture
def toy():
    yield from _registered((TOY, False))


@pytest.fixture
def refusing_first():
    yield from _registered((REFUSES, True))


@pytest.fixture
def pair():
    """An anisotropic, asymmetric point set and a rotated, shifted copy: ``Y = X Q^T + t``."""
    rng = np.random.default_rng(11)
    X = rng.normal(size=(400, 3)) * [3.0, 2.0, 1.0]
    X += 0.4 * X[:, [1]] ** 2 * [0.0, 0.0, 1.0]  # bent: third-order moments fix every sign
    Q = random_rotoreflection(rng, False)
    return X, X @ Q.T + [1.0, -2.0, 0.5], Q


def test_pose_by_a_registered_method(toy, pair):
    X, Y, Q = pair
    p, q = invpose.pose(X, method="toy"), invpose.pose(X, method="principal")
    assert p.method == "toy" and p.details == {"toy": True} and not p.degenerate
    assert np.allclose(p.rotation, q.rotation @ G, atol=1e-12)
    # a consistent normal form: equivariant like the built-in ones
    assert angle_between(invpose.pose(Y, method="toy").rotation, Q @ p.rotation) < 1e-6
    # "auto" does not pick a method whose conditioning test refuses
    assert invpose.pose(X).method == "principal"


def test_align_starts_from_and_collects_hypotheses_of_a_registered_method(toy, pair):
    X, Y, Q = pair
    res = invpose.align(X, Y, method="toy")
    assert not res.degenerate and angle_between(res.rotation, Q) < 1e-6
    ma, mb = object_moments(X, order=4), object_moments(Y, order=4)
    labels = [label for label, _ in candidates(ma, mb, "principal", np.eye(3), True)]
    assert "toy-start" in labels and "canterakis-proper" in labels and "principal" in labels
    start = dict(candidates(ma, mb, "principal", np.eye(3), True))["toy-start"]
    assert angle_between(start, Q) < 1e-6


def test_auto_falls_back_along_the_table(refusing_first, pair):
    X, Y, Q = pair
    assert method_names()[0] == "refuses"
    assert invpose.pose(X, method="refuses").degenerate
    p = invpose.pose(X)
    assert p.method == "principal" and not p.degenerate
    assert any("refuses was degenerate (the toy refuses); used principal" in w for w in p.warnings)
    res = invpose.align(X, Y)
    assert not res.degenerate and angle_between(res.rotation, Q) < 1e-6
    assert any("refuses was degenerate" in w and "used principal" in w for w in res.warnings)


def test_cli_method_choices_follow_the_table(toy, capsys):
    with pytest.raises(SystemExit) as e:
        main(["align", "--help"])
    assert e.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "{auto,principal,canterakis,toy}" in text and "a test's toy" in text
    assert main(["align", "--json", "--seed", "7", "--method", "toy"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["demo"]["rotation_error_deg"] < 1e-6


def test_unknown_method_is_an_input_error_listing_the_valid_ones(pair, capsys):
    X, Y, _ = pair
    for call in (lambda: invpose.pose(X, method="bogus"), lambda: invpose.align(X, Y, method="bogus"),
                 lambda: align_moments(object_moments(X), object_moments(Y), method="bogus")):
        with pytest.raises(InputError, match="unknown method 'bogus': use one of auto, principal, canterakis"):
            call()
    with pytest.raises(SystemExit) as e:
        main(["align", "--method", "bogus"])
    assert e.value.code == 2
    assert "bogus" in capsys.readouterr().err
