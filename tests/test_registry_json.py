"""The registry's declarations as data: ParamSpec.kind and the to_dict of both specs."""

from __future__ import annotations

import json

import pytest

from gridcover.planners import PLANNERS, ParamSpec


def test_every_declaration_is_json_with_the_documented_keys():
    for spec in PLANNERS.values():
        d = spec.to_dict()
        assert json.loads(json.dumps(d)) == d
        keys = ["name", "summary", "citation", "online", "goal", "sensors", "motions", "params"]
        assert list(d) == keys
        assert (d["name"], d["online"], d["goal"]) == (spec.name, spec.online, spec.goal)
        assert (d["sensors"], d["motions"]) == (list(spec.sensors), list(spec.motions))
        for p, pd in zip(spec.params, d["params"], strict=True):
            assert pd == p.to_dict()
            assert list(pd) == ["name", "kind", "default", "help", "choices", "low", "high"]
            assert pd["kind"] in ("choice", "int", "float", "bool", "str")
            assert p.coerce(pd["default"]) == p.default


def test_the_registry_parameters_kinds():
    kinds = {(s.name, p.name): p.kind for s in PLANNERS.values() for p in s.params}
    assert kinds[("tracc", "sweep")] == "choice"
    assert kinds[("tracc", "skip_sensed")] == "bool"
    assert kinds[("ccdstar", "alpha")] == "float"
    assert kinds[("ccdstar", "radius")] == "int"
    assert kinds[("lsp", "enclosure")] == "int"


@pytest.mark.parametrize(
    ("spec", "kind"),
    [
        (ParamSpec("a", "x", "text"), "str"),
        (ParamSpec("a", 1, "int", choices=(1, 2), type=int), "choice"),
        (ParamSpec("a", True, "a flag", type=lambda v: v), "bool"),
        (ParamSpec("a", 0.5, "f", low=0.0, high=1.0, type=float), "float"),
    ],
)
def test_kind_follows_choices_then_type_then_default(spec, kind):
    assert spec.kind == kind
    d = spec.to_dict()
    assert d["kind"] == kind and d["choices"] == (list(spec.choices) if spec.choices else None)
