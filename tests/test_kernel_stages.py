"""The ferry kernel's generator in stages, and its optional physics as objects.

The truth for the first tests is the generator as it was before it was written in
stages: the sha256 of the source it generated, and of the run-time parameter vectors
(names and values) it asked for, for every kind of layout the package builds (the
default ferry with every metric, the search mode's registry subsets, histories, single
precision, a third actuator, the bare hull, the seed-literal ferry, every optional
physics switched off one at a time, the sizing problem's design columns, a second
controller input, a sway-roll fin plant with a radiation memory term and an odd-order
filter). The stages must emit the same bytes: the kernel computes what it computed,
in the same order (``tests/test_core_reference.py`` holds it to the plain reference).

The values are taken on a loop whose discretised blocks are fixed numbers (not a ZOH
of the plant, whose last bits would depend on the machine's linear algebra), so a
hash of their ``repr`` is a property of the generator alone.

The last tests hold the design's point: every physics switch of ``FoilModel`` has
exactly one physics object (``optiride.foil_terms.PHYSICS``), and what an object
declares as its parameter names is, for every actuator of these layouts, exactly the
names of the values it computes, in the same order.
"""

import dataclasses
import hashlib

import numpy as np
import pytest

from optiride import kernel
from optiride.foil_terms import (CAVITATION, CAVITY_LIFT, EMERGENCE, ORBITAL, PHYSICS, SMITH,
                                 STALL)
from optiride.heave_pitch import vessel_layout
from optiride.layout import (Actuator, Controller, ControllerInput, Filter, FoilModel, Layout,
                             Output, Plant)
from optiride.loop import prepare_loop
from optiride.metrics import actuator_metrics, needed, signal_metrics
from optiride.vessel import default_vessel, seed_vessel


def _third_actuator_vessel(vessel):
    """The ferry with a second T-foil (3 m^2, 20 m ahead of the c.o.g., 2.5 m deep): as
    ``bench/bench_simulator.py``'s ``third_actuator_vessel``."""
    second = dataclasses.replace(vessel.actuator("tfoil"), name="tfoil2", prefix="t2",
                                 area=3.0, x=20.0, depth=2.5)
    return dataclasses.replace(vessel, actuators=vessel.actuators + (second,))


def _with_physics(layout, name, **changes):
    """``layout`` with actuator ``name``'s FoilModel changed."""
    acts = tuple(dataclasses.replace(a, physics=dataclasses.replace(a.physics, **changes))
                 if a.name == name else a for a in layout.actuators)
    return dataclasses.replace(layout, actuators=acts)


def _with_actuator(layout, name, **changes):
    acts = tuple(dataclasses.replace(a, **changes) if a.name == name else a
                 for a in layout.actuators)
    return dataclasses.replace(layout, actuators=acts)


def _sway_roll_memory_layout():
    """A sway-roll plant with a two-state radiation memory term, a roll fin with flow
    terms, orbital velocity, stall and a section fit, and a third-order filter (an odd
    modal block): structure the ferry does not have."""
    plant = Plant(("sway", "roll"), ("m", "rad"), mass=((900.0, 40.0), (40.0, 6.0e4)),
                  damping=((200.0, 30.0), (30.0, 9.0e3)), stiffness=((0.0, 0.0), (0.0, 5.0e4)),
                  memory=(((-1.0, 0.5), (-0.5, -1.0)), ((1.0, 0.0), (0.0, 2.0)),
                          ((3.0, 0.0), (0.0, 4.0))))
    n = plant.n_states
    z = 2.5
    fin = Actuator("fin", "fn", "fin", area=1.2, cl_alpha=3.0, force=(1.0, -z), depth=2.5,
                   immersion=(0.0,) * n, eta_x=0.0, incidence=(0.0, 0.0, 0.7, 0.0, 0.0, 0.0),
                   flow_velocity=(0.0, 1.0, 0.0, -z, 0.0, 0.0), angle_min=-0.4,
                   angle_max=0.4, rate_max=0.35, servo_time=0.1, sign=1.0,
                   physics=FoilModel(section_fit=(0.4, 0.1, 6.0, 2.0), a0=6.0,
                                     section_cl_alpha=3.0, stall=(1.0, 0.03),
                                     emergence=(0.6, 0.0), orbital=True))
    roll = Output("roll", "rad", (0.0, 0.0, 1.0, 0.0, 0.0, 0.0), (0.0, 0.0),
                  ("rad_per_rad", "rad_per_rad_s", "rad_s_per_rad"), history="roll_rad",
                  diverge_above=10.0)
    rate = Output("roll_rate", "rad/s", (0.0, 0.0, 0.0, 1.0, 0.0, 0.0), (0.0, 0.3),
                  ("s", "", "s2"))
    filt = Filter("roll_f", "roll", (1.0, 0.0, 0.0), (1.0, 2.0, 3.0, 4.0), "rad",
                  history="roll_f_rad")
    metrics = (signal_metrics("roll", "rad", "rad") + actuator_metrics(fin)
               + signal_metrics("roll_f", "rad", "rad"))
    metrics = tuple(dataclasses.replace(m, quantities=tuple(
        "filt:roll_f" if q == "out:roll_f" else q for q in m.quantities)) for m in metrics)
    ctrl = Controller("fin", (ControllerInput("roll"), ControllerInput("roll_rate", ("p", "d"))),
                      bias=True)
    return Layout(plant, (fin,), (roll, rate), (ctrl,), metrics, filters=(filt,),
                  name="sway-roll with memory")


def _variants():
    """{name: (layout, record, precision)} of every layout kind the hashes cover."""
    from optiride.objectives import metrics_needed
    from optiride.problems import make_problem
    from optiride.problems.sizing import sizing_design

    ferry = default_vessel()
    full = vessel_layout(ferry)
    paper = make_problem("paper", duration_s=60.0, transient_s=10.0)
    search = vessel_layout(ferry, metrics=needed(full.metrics, paper.search_metric_names()))
    smooth = make_problem("paper", objectives={"sickness": "msdv", "cavitation": "smooth"},
                          duration_s=60.0, transient_s=10.0)
    search_smooth = vessel_layout(ferry, metrics=needed(full.metrics,
                                                        smooth.search_metric_names()))
    sizing = vessel_layout(ferry, design=sizing_design(ferry))
    sizing_search = vessel_layout(ferry, design=sizing_design(ferry), metrics=needed(
        full.metrics, metrics_needed(sizing, make_problem("sizing").settings)))
    three = vessel_layout(_third_actuator_vessel(ferry))
    v = {
        "ferry": (full, False, "f64"),
        "ferry_record": (full, True, "f64"),
        "ferry_f32": (full, False, "f32"),
        "ferry_f32_record": (full, True, "f32"),
        "search": (search, False, "f64"),
        "search_f32": (search, False, "f32"),
        "search_record": (search, True, "f64"),
        "search_smooth": (search_smooth, False, "f64"),
        "third_actuator": (three, False, "f64"),
        "third_actuator_record": (three, True, "f64"),
        "bare_hull": (vessel_layout(ferry.without_actuators()), False, "f64"),
        "bare_hull_record": (vessel_layout(ferry.without_actuators()), True, "f64"),
        "seed_ferry": (vessel_layout(seed_vessel()), False, "f64"),
        "seed_ferry_record": (vessel_layout(seed_vessel()), True, "f32"),
        "pitch_pid": (vessel_layout(ferry, "wva-pitch-pid"), False, "f64"),
        "sizing": (sizing, False, "f64"),
        "sizing_f32": (sizing, False, "f32"),
        "sizing_search": (sizing_search, False, "f64"),
        "cavity_lift_off": (_with_physics(full, "tfoil", cavity_lift=False), False, "f64"),
        "stall_off": (_with_physics(full, "tfoil", stall=None), False, "f64"),
        "smith_off": (_with_physics(full, "tfoil", smith=False), False, "f64"),
        "orbital_off": (_with_physics(full, "tfoil", orbital=False), False, "f64"),
        "emergence_off": (_with_physics(full, "tfoil", emergence=None), False, "f64"),
        "free_surface_on": (_with_physics(full, "tfoil", emergence=(0.8, 1.6)), False, "f64"),
        "free_surface_sizing": (_with_physics(sizing, "tfoil", emergence=(0.8, 1.6)), False,
                                "f64"),
        "section_fit_off": (_with_physics(full, "tfoil", section_fit=None, cavity_lift=False),
                            False, "f64"),
        "tfoil_no_cavitation": (_with_physics(full, "tfoil", cavitates=False,
                                              cavity_lift=False), False, "f64"),
        "flaps_cavitate": (_with_physics(full, "flaps", cavitates=True), False, "f64"),
        "no_flow_terms": (_with_physics(_with_actuator(full, "tfoil", flow_velocity=None),
                                        "tfoil", orbital=False), False, "f64"),
        "sway_roll_memory": (_sway_roll_memory_layout(), False, "f64"),
        "sway_roll_memory_record": (_sway_roll_memory_layout(), True, "f32"),
    }
    return v


def _fixed_loop(layout):
    """A loop of ``layout`` at 15 m/s, dt 0.05 s, whose discretised plant and filters are
    fixed numbers (see the module doc)."""
    n, m = layout.plant.n_states, layout.plant.n_dof
    ad = np.arange(n * n, dtype=float).reshape(n, n) / 7.0 + 0.25
    bd = np.arange(n * m, dtype=float).reshape(n, m) / 11.0 - 0.5
    filters = []
    for f in layout.filters:
        k = len(f.den) - 1
        filters.append((np.arange(k * k, dtype=float).reshape(k, k) / 3.0 - 1.0,
                        np.arange(k, dtype=float) / 5.0 + 0.1,
                        np.arange(k, dtype=float) / 9.0 - 0.3, 0.125))
    z = np.zeros((3, m))
    return prepare_loop(layout, dt=0.05, speed=15.0, n_transient=0, force_out=z, force_mid=z,
                        eta=np.zeros((3, len(layout.actuators))),
                        discrete=(ad, bd, tuple(filters)))


def _sha(text):
    return hashlib.sha256(text.encode()).hexdigest()


def fingerprints(name, layout, record, precision):
    """(source, parameter names, parameter values) sha256 of one variant."""
    src = kernel.generate_source(layout, record, kernel.CHUNK, precision)
    names = kernel.parameter_names(layout)
    values = kernel.parameter_values(layout, _fixed_loop(layout))
    assert len(values) == len(names), name
    return (_sha(src), _sha("\n".join(names)),
            _sha("\n".join(repr(float(x)) for x in values)))


#: The fingerprints of the generator before it was written in stages; the sources'
#: hashes since re-taken for one intended change, the condition quantities (amp, rate,
#: dry, cav, stall, vent) measured at their threshold crossings (``kernel.crossing``:
#: each kept one's margin at the previous step in a buffer row of its own, and the
#: part of the step it is positive), which every variant has (each has an actuator with
#: its time-fraction metrics); the parameters' names and values did not change.
EXPECTED = {
    'ferry': (
        '39b2fe0e183d182a13978057928e8b175b28d65fcbb91d7b4c6c882208aa119e',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'ferry_record': (
        '30a67b81e0c9aa52ee8fd3503e4272dc5d6a4d9b99e20f6e45cdecd83fb70021',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'ferry_f32': (
        '3452485fbf0cf4aa42c91c2615035f9789cf93da72941b0cc085018daa41f7fc',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'ferry_f32_record': (
        '0ce7c2c47fe20c455feb8fac35f6595f1b704137d2e578800ba150daf3b2ab34',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'search': (
        '3c40708ca4a773532eb85895c2da6402821d882b96b33ef32023812f7aaef979',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        '2e828bc7b3b7964507ae37ee026229df45d0eb82a43fa82e3d9202f6229de2b4'),
    'search_f32': (
        'bf2fda901db316a4f8dd3f5d4a9c986100ef6ee731f8e16135363c79e585ac2a',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        '2e828bc7b3b7964507ae37ee026229df45d0eb82a43fa82e3d9202f6229de2b4'),
    'search_record': (
        '77d92eff10d8bf8b526ca6d1b93f6f56b4a9473aa15bcf763d328349279bb04a',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        '2e828bc7b3b7964507ae37ee026229df45d0eb82a43fa82e3d9202f6229de2b4'),
    'search_smooth': (
        '51d71ce319b55a3e4ffafc5bea3a00074883fb4e15f973f81f424cea6315e864',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        '2e828bc7b3b7964507ae37ee026229df45d0eb82a43fa82e3d9202f6229de2b4'),
    'third_actuator': (
        '7c6c1bddde1fc9efaa6fa33b9dd8d9eba97beea5c6018af238aa9b76b0aa2615',
        '6fb29880d45936531c2170a9d2e79f77c0ff1bcfe998fe78fec9dbaab34d8d6b',
        '9c812e175d56b031cbbcae5a94251adf3f1ee1ab5b8aeb91bcbffeaea73ced9b'),
    'third_actuator_record': (
        'd8b37344f4b074fb10274197470377aba8512d22184bebda02ed3b8fa60bd92c',
        '6fb29880d45936531c2170a9d2e79f77c0ff1bcfe998fe78fec9dbaab34d8d6b',
        '9c812e175d56b031cbbcae5a94251adf3f1ee1ab5b8aeb91bcbffeaea73ced9b'),
    'bare_hull': (
        '6f633fdf1cebbd646490373a25ab08b09f558878df5039eac224c04df43983ff',
        '3ea7c2bd123bdcc42ca38d16d4a93c75e3c63ce27efc6d07b22fd80ed8fea2fa',
        'ad27e4fd065f6bcaf53db4e9ec71c0961f0ad177898afb63c7b8dc077d2fbbdd'),
    'bare_hull_record': (
        '34e3cef810b9e09d8e43b257752404156ff7a9b63478c3b75554817250e24579',
        '3ea7c2bd123bdcc42ca38d16d4a93c75e3c63ce27efc6d07b22fd80ed8fea2fa',
        'ad27e4fd065f6bcaf53db4e9ec71c0961f0ad177898afb63c7b8dc077d2fbbdd'),
    'seed_ferry': (
        '066b174bd4d8b515ee6c652d36d38cf327c6e49684c258cd9234760cc31f7deb',
        'b73fdbedd4ec5c1da1d58a08ded7715819c001dcce920a9f36a95829d1ae11f6',
        'ae09adb1726d332efcbedc84a5d88054df1efe125151291fb94bf9d91cba496f'),
    'seed_ferry_record': (
        '3f9d27d9c29d1b43daa6aeb78e0296c48dfb3a11dce58b9157c0fe82862adc7a',
        'b73fdbedd4ec5c1da1d58a08ded7715819c001dcce920a9f36a95829d1ae11f6',
        'ae09adb1726d332efcbedc84a5d88054df1efe125151291fb94bf9d91cba496f'),
    'pitch_pid': (
        'df22582cf3ff9995947f9b6c6e8549aa6738dd2b06cdebb92430bb8ee02eb6ff',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'sizing': (
        '6ebf62397a612f36b0b6ee894fcaf18f794a6e6aa896254992cb87b56b097eb2',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'sizing_f32': (
        'f1e4a418723a6e91b78bdb7a7113e0dd568fa67e41c129c29fa33b341141bceb',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'sizing_search': (
        '38e29ac248e243fb5f596b221ad17cd89882768fb57c9837f9bcb23adbb7510f',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        '2e828bc7b3b7964507ae37ee026229df45d0eb82a43fa82e3d9202f6229de2b4'),
    'cavity_lift_off': (
        'f347be0b9769d923b976fa359a0332e4a820096e742805bcb24396e972c24037',
        'e2c86021d933ae49b19dad41565292429bad608ab8df1a4ecae3bc182d52e3d0',
        'a0c26912bc5ae158b003b0dde1fcd7287c5c2e8bd3b43c2e96d25973deab29be'),
    'stall_off': (
        '272d0d67c5fc9e697088a6293e5fde8c010fb7c1fa47c16a28b28fb1bbd76a1a',
        '13eae79507aa37c651297fa094f6db38d42667d09b04b5f0d5c22c468e58ba55',
        'a4cba7da7a8947d3f23ffa1b4c4219e7de05f421ca20dbdf8109f3e29d868989'),
    'smith_off': (
        '77d3dc5372f3da180eb748d1e5f24309dc0cc198347fc1b1c5cff6f6fab9d040',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'orbital_off': (
        'b7017b637c3309bb3786a56cb3ecd7a82701e5230b4c0f7be356328fd5a0197a',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'emergence_off': (
        '1f6385d3e015bd72ec18f1d68e138db196d6a1076cdb8ed6e66c7b7e569250e7',
        'ad3f60aa31637d90805ecef74224267c7557a81fff0c637292cd1907c3cf5f14',
        'db04ffaab1563a5e38aa8d751ed72c8090686c41879bc2f09ef80c7019be34b4'),
    'free_surface_on': (
        '2556e0f8cc388d5088b06b9cc570508ec81a27794f7a8a73cb455ffaf801bca6',
        'b503e551c3af98502dd03a261e68ae3c08afdf7dd3ea28daf881a1989bc293e1',
        'd05ce3326f9cbdbd16ffc4968d90e5074aef8482c072b0671e021dc3958b1f17'),
    'free_surface_sizing': (
        'd8f64441ba0e0eb71563205ffa36f2289be66d340b8892a775ddc15911d9b487',
        'b503e551c3af98502dd03a261e68ae3c08afdf7dd3ea28daf881a1989bc293e1',
        'd05ce3326f9cbdbd16ffc4968d90e5074aef8482c072b0671e021dc3958b1f17'),
    'section_fit_off': (
        '27de8b8a38cd86e80bda68ca5a509904e84bc730f8a7a6516d3dc212206cb8cf',
        '5f2a25d7b986575488bf0c795b4d392d6ad8b4fa4a4c1fe2b3254b884820c382',
        '0742ca970173eabed769bedc3ee63634b2aa7a500888463e9ef273961e582295'),
    'tfoil_no_cavitation': (
        '8ad7751696c85c64798cb93edd0c4803213c113ad922f478c4f2de9c5b68b4c2',
        'e2c86021d933ae49b19dad41565292429bad608ab8df1a4ecae3bc182d52e3d0',
        'a0c26912bc5ae158b003b0dde1fcd7287c5c2e8bd3b43c2e96d25973deab29be'),
    'flaps_cavitate': (
        '871705225d8fee56a8db3d966a67334c0a6fc9f20fa1fccd27f51050910b95a6',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'no_flow_terms': (
        '2f86b850b694859f41448dbaea33a07e7a824404bb278025767b1798665949c5',
        'ee666647f6078fcb8810954dff1caeb216f3d6ed8b5668e8c91003fcc20f2d4d',
        '16dcb4211deb8b5f46ae504880518f05c3cef3452e3e9aeedf277a2dbd3ed65e'),
    'sway_roll_memory': (
        'cc856d68d0ad074fc071d118557839efdba23ea9b95c8474c59d7a047a9e7995',
        '6f3ebad77192cdc2cded0ed085d868ba5b7c3caa006527972fe8890d37d175e3',
        '2dbf7bcc3bc1b506b7df4209fb67344e34bb6170e513cbb626aeb76ce1b615e3'),
    'sway_roll_memory_record': (
        '530236a960f0517cf28a6833d5233ebe4c79fd22b8ca1efeb60cf4accddd7e5c',
        '6f3ebad77192cdc2cded0ed085d868ba5b7c3caa006527972fe8890d37d175e3',
        '2dbf7bcc3bc1b506b7df4209fb67344e34bb6170e513cbb626aeb76ce1b615e3'),
}


@pytest.fixture(scope="module")
def variants():
    return _variants()


def test_every_variant_generates_the_same_source_and_parameters(variants):
    assert set(variants) == set(EXPECTED)
    bad = []
    for name, (layout, record, precision) in variants.items():
        got = fingerprints(name, layout, record, precision)
        for what, g, e in zip(("source", "parameter names", "parameter values"), got,
                              EXPECTED[name]):
            if g != e:
                bad.append(f"{name}: {what}")
    assert not bad, "changed: " + ", ".join(bad)


#: Fields of ``FoilModel`` that are the section's numbers (read by the objects), not
#: switches of a physics.
SECTION_NUMBERS = ("a0", "section_cl_alpha")


def test_every_physics_switch_of_the_foil_model_has_exactly_one_object():
    switches = sorted(f.name for f in dataclasses.fields(FoilModel)
                      if f.name not in SECTION_NUMBERS)
    assert sorted(t.switch for t in PHYSICS) == switches
    assert len({type(t) for t in PHYSICS}) == len(PHYSICS)


def test_an_objects_parameter_names_are_those_of_the_values_it_computes(variants):
    """For every actuator of every variant and each physics object: the names it
    declares are, in order, the keys of the values it computes at any speed, and the
    kernel's parameter vector holds exactly those, after the actuator's core ones
    (whose values are computed under those names too), with those values."""
    checked = 0
    for name, (layout, _, _) in variants.items():
        names = kernel.parameter_names(layout)
        loop = _fixed_loop(layout)
        values = dict(zip(names, kernel.parameter_values(layout, loop)))
        for ai, a in enumerate(layout.actuators):
            own = []
            for term in PHYSICS:
                declared = term.names(a)
                for speed in (loop.speed, 2.5, 20.6):
                    computed = term.parameters(a, speed)
                    assert tuple(computed) == declared, (name, a.name, type(term).__name__)
                    assert all(isinstance(v, float) and np.isfinite(v)
                               for v in computed.values())
                assert declared == () or term.on(a), (name, a.name, type(term).__name__)
                for k, v in term.parameters(a, loop.speed).items():
                    assert values[f"a{ai}_{k}"] == v, (name, a.name, k)
                own += declared
                checked += len(declared)
            segment = [n[len(f"a{ai}_"):] for n in names if n.startswith(f"a{ai}_")]
            assert segment == list(kernel.ACTUATOR_PARAMETERS) + own, (name, a.name)
            for drag in (False, True):
                core = kernel.actuator_values(a, loop.lift_gains[ai], loop.dt, loop.speed, drag)
                assert tuple(core) == kernel.ACTUATOR_PARAMETERS, (name, a.name)
    assert checked > 100


def test_the_objects_quantities_are_the_registrys_and_the_kernel_defines_them_all():
    """A physics' quantities (``stall``, ``vent``, ``cav``, ...) are each declared by one
    object, are quantities of the metric registry, and the generated kernel has a
    source for every registry quantity of every actuator (0 where a physics is off)."""
    from optiride.metrics import ACT_QUANTITIES

    declared = [q for t in PHYSICS for q in t.quantities]
    assert len(set(declared)) == len(declared)
    assert set(declared) <= set(ACT_QUANTITIES)
    for layout in (vessel_layout(default_vessel()), vessel_layout(seed_vessel())):
        q = kernel._quantities(kernel._Kernel(layout, False, kernel.CHUNK, "f64"))  # noqa: SLF001
        assert {f"act:{a.name}:{x}" for a in layout.actuators for x in ACT_QUANTITIES} <= set(q)


@pytest.mark.parametrize("variant, term", [
    ("stall_off", STALL), ("emergence_off", EMERGENCE), ("cavity_lift_off", CAVITY_LIFT),
    ("orbital_off", ORBITAL), ("smith_off", SMITH), ("tfoil_no_cavitation", CAVITATION)])
def test_switching_one_physics_off_takes_away_its_own_parameters_and_lines(variants, variant,
                                                                          term):
    """The T-foil with one physics off: the kernel's vector loses that object's
    parameters (and, where its switch takes another with it, that one's: no cavitation,
    no cavity lift), its source loses lines, and nothing else of the layout moves."""
    full, record, precision = variants["ferry"]
    off = variants[variant][0]
    tf = full.actuator("tfoil")
    gone = set(kernel.parameter_names(full)) - set(kernel.parameter_names(off))
    lost = [t for t in PHYSICS if t.on(tf) and not t.on(off.actuator("tfoil"))]
    assert term in lost
    assert gone == {f"a0_{n}" for t in lost for n in t.names(tf)}
    assert set(kernel.parameter_names(off)) <= set(kernel.parameter_names(full))
    src_full = kernel.generate_source(full, record, kernel.CHUNK, precision).splitlines()
    src_off = kernel.generate_source(off, record, kernel.CHUNK, precision).splitlines()
    assert len(src_off) < len(src_full)


def _switched(variant):
    """The ferry's layout with its physics switched the other way from the default, in
    two layouts (each a kernel to compile): "off", every optional physics of the T-foil
    off and the flaps cavitating; "free_surface", the T-foil not cavitating and its lift
    loss near the free surface on."""
    full = vessel_layout(default_vessel())
    if variant == "off":
        off = _with_physics(full, "tfoil", stall=None, smith=False, orbital=False,
                            section_fit=None, cavity_lift=False, emergence=None)
        return _with_physics(off, "flaps", cavitates=True)
    return _with_physics(full, "tfoil", cavitates=False, cavity_lift=False,
                         emergence=(0.8, 1.6))


@pytest.mark.slow
@pytest.mark.parametrize("variant", ["off", "free_surface"])
def test_the_kernel_equals_the_reference_with_each_physics_switched(variant):
    """Each object is read by the kernel and the plain reference alike: with the
    physics switched the other way (each one's off branch, or on where it is off by
    default), every metric agrees to 1e-9 (as tests/test_core_reference.py holds the
    default ferry, every physics at its default)."""
    from optiride import BatchSimulator
    from optiride.conditions import SeaCondition
    from optiride.loop import loop_from_condition
    from optiride.reference import simulate_one
    from optiride.simulate import evaluate_chunk

    sim = BatchSimulator(default_vessel(),
                         [SeaCondition(40, 5, seed=31, duration_s=40, transient_s=10)])
    layout = _switched(variant)
    loop = loop_from_condition(layout, sim.prepared[0])
    g = np.zeros((3, len(layout.gain_names)))
    g[:, layout.gain_names.index("fl_mean_rad")] = np.radians(7.5)
    g[1, :6] = (0.05, 0.1, 0.005, 0.05, 0.1, 0.005)
    g[2, :6] = (0.3, 0.6, 0.03, 0.2, 0.4, 0.02)
    metrics, diverged = evaluate_chunk([loop], g)
    for i, row in enumerate(g):
        ref, div, _ = simulate_one(loop, row)
        assert not div and not diverged[i, 0]
        for m, want in ref.items():
            assert metrics[m][i, 0] == pytest.approx(want, rel=1e-9, abs=1e-12), (i, m)


if __name__ == "__main__":          # print the fingerprints (to refresh EXPECTED)
    for key, (lay, rec, prec) in _variants().items():
        print(f"    {key!r}: {fingerprints(key, lay, rec, prec)!r},")
