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
#: its time-fraction metrics), and the buffer's rows padded by a cache line (``STRIDE``);
#: the parameters' names and values did not change.
EXPECTED = {
    'ferry': (
        'db9790ad933756b17f44fab86bcb37c05fbc846cb4fe8dba1a402b8684656883',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'ferry_record': (
        'c57e49c00038c0bdd752219871d13efefaab3bb4bf09238baefa9fd4b4a5c57c',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'ferry_f32': (
        '151ac2c7bc208e905302fd9ceaad8247cc267cb54411411c8000f89b20594048',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'ferry_f32_record': (
        '4cdb38221134c005ed36c9cc4ad9a594eaa88491d1fd8d9df4c96e6bb868dc50',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'search': (
        'dff32b07f37958c4a9ccb8735baaae57fefe3165b5e5e2eda6057e4cadd8f91a',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        '2e828bc7b3b7964507ae37ee026229df45d0eb82a43fa82e3d9202f6229de2b4'),
    'search_f32': (
        'f84533d448aac61cdeb33a46688e0d19974d5e9c6474a686bb0ef18df79c3cca',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        '2e828bc7b3b7964507ae37ee026229df45d0eb82a43fa82e3d9202f6229de2b4'),
    'search_record': (
        'b1d5585416d3d49ef74de7fab9292b5e8bd47859c785ff7f3fcd129b05f29ef0',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        '2e828bc7b3b7964507ae37ee026229df45d0eb82a43fa82e3d9202f6229de2b4'),
    'search_smooth': (
        'b9c3afdd80f6c4d19b49eda748b4b5a3d6bc9d51465f19ad31defe8abd2a4795',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        '2e828bc7b3b7964507ae37ee026229df45d0eb82a43fa82e3d9202f6229de2b4'),
    'third_actuator': (
        'a0b6de1c0870874bf9c6bfb376993862915032604db7f5a14238d1434bc88f7d',
        '6fb29880d45936531c2170a9d2e79f77c0ff1bcfe998fe78fec9dbaab34d8d6b',
        '9c812e175d56b031cbbcae5a94251adf3f1ee1ab5b8aeb91bcbffeaea73ced9b'),
    'third_actuator_record': (
        '1e1bb803f9202f071feed277f46f989daf6e8eb48b00f77c4c33f9af5f364905',
        '6fb29880d45936531c2170a9d2e79f77c0ff1bcfe998fe78fec9dbaab34d8d6b',
        '9c812e175d56b031cbbcae5a94251adf3f1ee1ab5b8aeb91bcbffeaea73ced9b'),
    'bare_hull': (
        '463ccd07a8537a9df7b09c7b48f49be3b0c3d7c0feaadcb7f3cf573ad124757d',
        '3ea7c2bd123bdcc42ca38d16d4a93c75e3c63ce27efc6d07b22fd80ed8fea2fa',
        'ad27e4fd065f6bcaf53db4e9ec71c0961f0ad177898afb63c7b8dc077d2fbbdd'),
    'bare_hull_record': (
        'f6a7123a583c2f1162acae358b6656cfe441e1d6ca5a3357eea7937db35e437b',
        '3ea7c2bd123bdcc42ca38d16d4a93c75e3c63ce27efc6d07b22fd80ed8fea2fa',
        'ad27e4fd065f6bcaf53db4e9ec71c0961f0ad177898afb63c7b8dc077d2fbbdd'),
    'seed_ferry': (
        '0bdcff64f14724f1ae2c6b242a56fa217f766a05e466832c62c61cbfbc27eb83',
        'b73fdbedd4ec5c1da1d58a08ded7715819c001dcce920a9f36a95829d1ae11f6',
        'ae09adb1726d332efcbedc84a5d88054df1efe125151291fb94bf9d91cba496f'),
    'seed_ferry_record': (
        'fa74005f25e0b942822275263f46812b88cc507c000297a7e8da0ddf099970d4',
        'b73fdbedd4ec5c1da1d58a08ded7715819c001dcce920a9f36a95829d1ae11f6',
        'ae09adb1726d332efcbedc84a5d88054df1efe125151291fb94bf9d91cba496f'),
    'pitch_pid': (
        '6ebb61eeebd9b5bb0b5e6fba4cb9a63e89c0c91c4ab6f55cd25dafc459846eed',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'sizing': (
        'e21d5116988cf250fd9b5069b5e17f1f3b04a0ba9099cafcb80202e488791025',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'sizing_f32': (
        'fc35cadbfe5c207ac5226c629a14df67b3d730bad80d1c2b2f79147a7397229c',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'sizing_search': (
        'ebf97fd3c1cef0d349cf54abc3caa6394b09737644e6cb8b0b6f0a7856f680be',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        '2e828bc7b3b7964507ae37ee026229df45d0eb82a43fa82e3d9202f6229de2b4'),
    'cavity_lift_off': (
        'b4b9253f88bde27e31db14095a574a657a69c3ca911f5b3ea83e1e051148c176',
        'e2c86021d933ae49b19dad41565292429bad608ab8df1a4ecae3bc182d52e3d0',
        'a0c26912bc5ae158b003b0dde1fcd7287c5c2e8bd3b43c2e96d25973deab29be'),
    'stall_off': (
        '128910d38fbf03eb165c7a514c2c1f0f9f5a41177a85c560e545654e30413364',
        '13eae79507aa37c651297fa094f6db38d42667d09b04b5f0d5c22c468e58ba55',
        'a4cba7da7a8947d3f23ffa1b4c4219e7de05f421ca20dbdf8109f3e29d868989'),
    'smith_off': (
        '96340b983191ddf4ae1ff5abd8e965bc2533cf60024eee88253494f278741194',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'orbital_off': (
        '06b5cbe1994944f7e57ac63818b3bbf24ef8f14852c5c876bbfbb3c59074d25c',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'emergence_off': (
        '3754592d6d9a9c4e00be016f4f74b5bb568f13487f25d7f22484800e88c158fb',
        'ad3f60aa31637d90805ecef74224267c7557a81fff0c637292cd1907c3cf5f14',
        'db04ffaab1563a5e38aa8d751ed72c8090686c41879bc2f09ef80c7019be34b4'),
    'free_surface_on': (
        'e1f38f0d04dabdd9d2e0057fdeaae4c122d5c1d49d073c9ccb688d41977adf6a',
        'b503e551c3af98502dd03a261e68ae3c08afdf7dd3ea28daf881a1989bc293e1',
        'd05ce3326f9cbdbd16ffc4968d90e5074aef8482c072b0671e021dc3958b1f17'),
    'free_surface_sizing': (
        '02225eda9706d3b3d7046fa4f260a4beaf84c3c0ba1250e1b5ff1ce48b1bf102',
        'b503e551c3af98502dd03a261e68ae3c08afdf7dd3ea28daf881a1989bc293e1',
        'd05ce3326f9cbdbd16ffc4968d90e5074aef8482c072b0671e021dc3958b1f17'),
    'section_fit_off': (
        'cd9183529c2651d90f4063a4ae7b25b5dd28e98b8a73dc2bd39999d983ddc322',
        '5f2a25d7b986575488bf0c795b4d392d6ad8b4fa4a4c1fe2b3254b884820c382',
        '0742ca970173eabed769bedc3ee63634b2aa7a500888463e9ef273961e582295'),
    'tfoil_no_cavitation': (
        'd1666a06d85ae409213e699c3ba2be16828a7c47b0392aa34ea1ea170b3e868c',
        'e2c86021d933ae49b19dad41565292429bad608ab8df1a4ecae3bc182d52e3d0',
        'a0c26912bc5ae158b003b0dde1fcd7287c5c2e8bd3b43c2e96d25973deab29be'),
    'flaps_cavitate': (
        'dea0662eeef5a66e37de266b078c2a03e5dcacffe57c0a80ca9910f7bd1105b0',
        '8d66c1a4e9b184ab787fee18ad03eb8173060825c9882d67f84b549fe59c7d4b',
        'e6911cc78e46013dbd01ec843b9bb9e316c240a83085d9cc3cc500849878c98e'),
    'no_flow_terms': (
        'f84d6dd1c90c6ac9627b7e67f66d95e3b537acb8201f1fdb4d5780d265000208',
        'ee666647f6078fcb8810954dff1caeb216f3d6ed8b5668e8c91003fcc20f2d4d',
        '16dcb4211deb8b5f46ae504880518f05c3cef3452e3e9aeedf277a2dbd3ed65e'),
    'sway_roll_memory': (
        '7ae86e37682b8932a9b6865c930e206a19021c9cf8a795531ee2b93eac3de062',
        '6f3ebad77192cdc2cded0ed085d868ba5b7c3caa006527972fe8890d37d175e3',
        '2dbf7bcc3bc1b506b7df4209fb67344e34bb6170e513cbb626aeb76ce1b615e3'),
    'sway_roll_memory_record': (
        '40bcab59b1e63bd7a9c510f62cb4e6f6922f2a6fcd227bcbf133f921eeee7b34',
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
