"""Every component that a config in conf/ (experiments included) builds satisfies its Protocol in
:mod:`elastic_bench.contracts`: basis builders, initializers, refiners, the converters the refiners
make, and geodesic backends."""

import pytest
from hydra import compose, initialize_config_dir

from elastic_bench import contracts as c
from elastic_bench.app.config import build, build_bases
from elastic_bench.app.config import build_methods
from elastic_bench.core.paths import conf_dir, experiments_dir
from tests.extras import skip_without_extra

CONF = conf_dir()


def options(group: str) -> list[str]:
    return sorted(p.stem for p in (CONF / group).glob("*.yaml"))


def compose_with(overrides):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("config", overrides=overrides)


def assert_conforms(component, protocol):
    assert c.conforms(component, protocol), c.violations(component, protocol) or f"{component!r} is no {protocol.__name__}"


@pytest.fixture(scope="module")
def tiny_bases():
    from elastic_bench.bases.laplace import LaplaceBeltramiBasis
    from tests.meshes import icosphere

    builder = LaplaceBeltramiBasis(k=12)
    return builder.compute(icosphere(2)), builder.compute(icosphere(2))


def check_components(cfg, tiny_bases) -> int:
    """Checks the bases, method stages and judge that ``cfg`` builds; returns how many were checked."""
    from elastic_bench.core.basis import combine_bases
    from elastic_bench.core.convert import HybridConverter, make_converter
    from elastic_bench.methods.refine import HybridZoomOut

    methods = build_methods(cfg)
    checked = 0
    for method in methods:
        for stage in method.stages:
            assert_conforms(stage.step, c.Initializer if stage.is_init else c.Refiner)
            assert not c.conforms(stage.step, c.Refiner if stage.is_init else c.Initializer)
            if hasattr(stage.step, "fast"):  # the refiner converts through make_converter
                conv = make_converter(*tiny_bases, 10, stage.step.regularized, stage.step.fast)
                assert_conforms(conv, c.Converter)
            if isinstance(stage.step, HybridZoomOut):  # and its own block-wise converter
                hybrid = [combine_bases(b, b) for b in tiny_bases]
                assert_conforms(HybridConverter(*hybrid, (10, 10), stage.step.regularized, stage.step.fast), c.Converter)
            checked += 1
    for builder in build_bases(cfg, methods).values():
        assert_conforms(builder, c.BasisBuilder)
        checked += 1
    assert_conforms(build(cfg, "eval.geodesics"), c.GeodesicBackend)
    return checked + 1


@pytest.mark.parametrize("group, option", [(g, o) for g in ("basis", "init", "refiner", "geodesics", "method")
                                           for o in options(g)])
def test_every_group_option_satisfies_its_protocol(group, option, tiny_bases):
    skip_without_extra(group, option)
    if group == "basis":  # the hybrid basis is built from bases.lb and bases.elastic: at its own key
        name = "hybrid" if option == "hybrid" else "lb"
        cfg = compose_with([f"basis@bases.{name}={option}", "method=hybrid" if option == "hybrid" else "method=lb"])
        assert_conforms(build_bases(cfg, build_methods(cfg))[name], c.BasisBuilder)
    elif group == "init":
        assert_conforms(build(compose_with([f"init={option}"]), "init"), c.Initializer)
    elif group == "refiner":
        refiner = build(compose_with([f"refiner={option}"]), "refiner")
        assert_conforms(refiner, c.Refiner)
        if hasattr(refiner, "fast"):
            for fast in (True, False):
                from elastic_bench.core.convert import make_converter

                assert_conforms(make_converter(*tiny_bases, 10, refiner.regularized, fast), c.Converter)
    elif group == "geodesics":
        assert_conforms(build(compose_with([f"geodesics={option}"]), "eval.geodesics"), c.GeodesicBackend)
    elif option != "none":  # method=none: an experiment defines its methods
        assert check_components(compose_with([f"method={option}"]), tiny_bases) >= 3


@pytest.mark.parametrize("experiment", sorted(p.stem for p in experiments_dir().glob("*.yaml")))
def test_every_experiment_builds_components_that_satisfy_their_protocols(experiment, tiny_bases):
    skip_without_extra("experiments", experiment)
    assert check_components(compose_with([f"experiments={experiment}"]), tiny_bases) >= 3


def test_the_checks_catch_a_wrong_signature():
    class Backwards:
        def __call__(self, basis1, basis2, start):
            return start

    class Nameless:
        def distances(self, mesh, sources):
            return None

    assert isinstance(Backwards(), c.Refiner) and not c.conforms(Backwards(), c.Refiner)
    assert c.violations(Nameless(), c.GeodesicBackend) == ["Nameless has no 'name'"]
