#!/usr/bin/env python3
"""Writes the BO105-like hingeless rotor cases (seed 004, Hablowetz, Mannchen & Well):

  scripts/gen_bo105_case.py > cases/bo105_hover.case              pitch-driven rotor on a driven shaft
  scripts/gen_bo105_case.py --free-shaft > cases/bo105_governor.case  the same rotor on a free shaft
                                                                   whose torque comes from a governor
  scripts/gen_bo105_case.py --autopilot > cases/bo105_autopilot.case  mu = 0.1, pitch from the autopilot,
                                                                   cold start at zero pitch
  scripts/gen_bo105_case.py --fixed=T0,T1C,T1S                      mu = 0.1, that collective and cyclic
                                                                   (deg) prescribed: to measure the autopilot's J
  scripts/gen_bo105_case.py --ibc=0.2,0 > cases/bo105_ibc.case       mu = 0.26, 8 deg collective and a 4/rev
                                                                   collective IBC A cos(4 psi_b - phase) (deg)

Options: --elements=N (beams per blade, default 7: one per spanwise section), --nodes=2|3 (nodes per
beam, default 2), --revolutions=X (simulated time, default 2; --free-shaft: 17.5; --autopilot: 15;
--fixed, --ibc: 3).
Edit the parameters here, not the generated file (its blocks repeat per blade and node)."""
import math
import sys

from rotor_case_text import (autopilot_participant, fixed_pitch_drive, flight, g, governor_participant,
                             ibc_participant, multibody_header, strip_participant, vec)


def option(name, default):
    for a in sys.argv[1:]:
        if a.startswith(f"--{name}="):
            return type(default)(a.split("=", 1)[1])
    return default


def triple(name):
    return next((tuple(float(v) for v in a.split("=", 1)[1].split(",")) for a in sys.argv[1:]
                 if a.startswith(f"--{name}=")), None)


FREE_SHAFT = "--free-shaft" in sys.argv[1:]
AUTOPILOT = "--autopilot" in sys.argv[1:]
FIXED = triple("fixed")           # deg: T0, T1C, T1S
IBC = triple("ibc")               # deg: amplitude, phase
FORWARD = AUTOPILOT or FIXED is not None or IBC is not None
ELEMENTS = option("elements", 7)
NODES_PER_BEAM = option("nodes", 2)
REVOLUTIONS = option("revolutions", 17.5 if FREE_SHAFT else 15.0 if AUTOPILOT else 3.0 if FORWARD else 2.0)

# --- From the paper (seed 004, section 3) ---
BLADES = 4
OMEGA = 44.4                      # rad/s, rotor speed
OFFSET = 0.25                     # m, blade attachment offset from the shaft axis
PRECONE = math.radians(2.5)       # built-in precone at the attachment
TWIST = math.radians(-8.0)        # linear twist over the radius (zero at 0.75 R, the usual convention)
SECTIONS = 7                      # spanwise beam sections
STATIONS = 26                     # aero markers per blade
# --- Published BO105 data the paper does not give ---
RADIUS = 4.912                    # m (Padfield, Helicopter Flight Dynamics, BO105 data)
CHORD = 0.27                      # m, NACA 23012 section (no 23012 table is shipped: see below)
ROOT_CUTOUT = 0.2                 # r/R where the aerodynamic blade begins: an estimate, not a published figure
COLLECTIVE = math.radians(8.0)    # at 0.75 R: near the 1-g hover CT ~ 0.005 of a 2,300 kg BO105 in linear theory
# Spanwise distributions: the BO105's measured distributions could not be retrieved here, so the SHAPE
# below is assumed (a heavy, stiff root fitting, a soft blade neck, a uniform blade, tip weights) and the
# MAGNITUDES are scaled so that the model has the published rotating frequencies at 44.4 rad/s: first flap
# 1.12/rev (Padfield's flap frequency ratio), first lag 0.70/rev (soft in-plane), first torsion 3.8/rev
# (BO105 figures 3.5-4/rev), and a flap inertia about the shaft of 231.7 kg m^2 (Padfield's I_beta,
# Lock number 5.1). The scale was found with a separate Euler-Bernoulli estimate (no twist, precone or
# Coriolis); tests/structure (structure_bo105_rotating_frequencies) checks the model itself.
#   (outer end r in m, mass kg/m, EI flap N m^2, EI lag N m^2, GJ N m^2, polar inertia kg m)
SECTION_TABLE = [
    (0.55, 20.3, 4.43e4, 2.13e5, 1.33e4, 0.046),   # root fitting (blade bolts, the hub's blade arm)
    (0.95, 8.29, 1.18e4, 8.50e4, 2.65e3, 0.028),   # blade neck: the flexure of the hingeless rotor
    (1.50, 6.08, 1.77e4, 8.50e4, 4.86e3, 0.020),   # transition to the aerodynamic blade
    (2.50, 5.43, 1.48e4, 7.08e4, 4.42e3, 0.018),
    (3.50, 5.43, 1.48e4, 7.08e4, 4.42e3, 0.018),
    (4.40, 5.43, 1.40e4, 6.73e4, 4.20e3, 0.018),
    (RADIUS, 6.72, 1.33e4, 6.38e4, 3.98e3, 0.020),  # tip weights
]
EA, GA = 1.1e8, 1.0e8             # N, axial and shear stiffness (those of the BeamDyn reference blade)
assert len(SECTION_TABLE) == SECTIONS
# --- Free shaft (governor) ---
HUB_INERTIA = 250.0               # kg m^2, hub and drive train referred to the rotor: an estimate
BLADE_INERTIA = 231.7             # kg m^2, per blade about the shaft (the table above)
SHAFT_INERTIA = HUB_INERTIA + BLADES * BLADE_INERTIA
Q0 = 5000.0                       # N m, hover torque at 8 deg (aero.torque of bo105_hover.case: 4,600-5,200,
                                  # ringing with the lag mode)
D = 2 * Q0 / OMEGA                # N m s/rad, Q ~ Omega^2 at fixed pitch in hover
# The placed closed-loop pair: light damping so that the validation can read the poles off the response
# (two or more oscillations), and wn well below the rotor's own dynamics (the flap mode's damping, about
# 14 1/s, and the lag mode at 0.7/rev = 31 rad/s) so that the shaft behaves as the rigid inertia I. wn = 8
# rad/s gives a period of 0.82 s: 2 s after the step is 2.4 periods and e^-4.8 of the envelope.
WN, ZETA = 8.0, 0.3               # rad/s, -
KP = 2 * ZETA * WN * SHAFT_INERTIA - D
KI = SHAFT_INERTIA * WN ** 2
STEP, STEP_TIME, STEP_DURATION = math.radians(1.0), 0.3, 0.05  # collective step of the free-shaft case
# --- Forward flight (--autopilot, --fixed, --ibc) ---
MU = 0.26 if IBC is not None else 0.1
V_FORWARD = MU * OMEGA * RADIUS   # m/s
# The reference frames carry this pitch (the drivers prescribe the rest): zero for the autopilot's cold start,
# so that the run starts at zero pitch in its steady-rotation equilibrium, not with a jump of the collective.
REFERENCE_PITCH = 0.0 if AUTOPILOT else math.radians(FIXED[0]) if FIXED is not None else COLLECTIVE
# --autopilot: target thrust (N) and J = dy/dtheta (rows thrust N, roll N m, pitch N m; columns per rad of
# collective, cyclic_cos, cyclic_sin), by central differences of +-1 deg about (8, 0, 0) deg from --fixed runs
# (revolution means of aero.thrust and the shaft reaction moments over the third revolution).
AP_TARGET_THRUST = 22600.0         # N, the 1-g hover thrust of a 2,300 kg BO105
# --fixed=9,0,0 / 7,0,0 / 8,1,0 / 8,-1,0 / 8,0,1 / 8,0,-1 (third revolution; at (8, 0, 0): T ~ 29.1 kN,
# L ~ -1.2 kN m, M ~ -6.3 kN m)
AP_JACOBIAN = [217138.0, 3572.0, 22706.0, -8914.0, -198737.0, -75356.0, -49467.0, 74705.0, -204011.0]
AP_GAIN = 3.0

DT = math.radians(1.0) / OMEGA    # s, one degree of azimuth


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def rz(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


def ry(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, 0, s], [0, 1, 0], [-s, 0, c]]


def rx(a):
    c, s = math.cos(a), math.sin(a)
    return [[1, 0, 0], [0, c, -s], [0, s, c]]


def blade_frame(psi, pitch):
    """Rz(psi) Ry(-precone) Rx(pitch): e1 along the preconed blade, e2 toward the leading edge, e3 up."""
    r = matmul(matmul(rz(psi), ry(-PRECONE)), rx(pitch))
    return [r[i][0] for i in range(3)], [r[i][1] for i in range(3)]


def frame(e1, e2):
    return f"frame {{ {vec('e1', e1)} {vec('e2', e2)} }}"


def twist(r):
    return TWIST * (r / RADIUS - 0.75)


def section_at(r):
    for k, row in enumerate(SECTION_TABLE):
        if r <= row[0] + 1e-9:
            return k
    return len(SECTION_TABLE) - 1


blade_length = RADIUS - OFFSET
nodes_per_blade = ELEMENTS * (NODES_PER_BEAM - 1) + 1


def element_ends():
    """Element boundaries (radius, m): each section split into ELEMENTS / SECTIONS equal beams when that
    divides, so that every beam lies in one section; else equal beams, each in the section of its middle."""
    if ELEMENTS % SECTIONS == 0:
        per = ELEMENTS // SECTIONS
        ends = [OFFSET]
        for k, row in enumerate(SECTION_TABLE):
            start = OFFSET if k == 0 else SECTION_TABLE[k - 1][0]
            ends += [start + (row[0] - start) * (j + 1) / per for j in range(per)]
        return ends
    return [OFFSET + blade_length * e / ELEMENTS for e in range(ELEMENTS + 1)]


ENDS = element_ends()


def node_radius(i):
    """Radius of blade node i (element ends, and the middles of three-node beams)."""
    e, j = divmod(i, NODES_PER_BEAM - 1)
    if e == ELEMENTS:
        return ENDS[-1]
    return ENDS[e] + (ENDS[e + 1] - ENDS[e]) * j / (NODES_PER_BEAM - 1)
out = []
w = out.append
w("# GENERATED by scripts/gen_bo105_case.py (edit the script, not this file).")
w("# A BO105-like hingeless four-blade rotor after seed 004 (Hablowetz, Mannchen & Well): four elastic blades")
w(f"# on a rigid hub, Omega = {g(OMEGA)} rad/s, blade attachment offset {g(OFFSET)} m, {g(math.degrees(PRECONE))} deg built-in")
w(f"# precone, {g(math.degrees(TWIST))} deg linear twist, {SECTIONS} spanwise beam sections, {STATIONS} aero markers per blade, and the")
w("# pitch prescribed at a one-degree-of-freedom root joint (a driven revolute about the preconed blade axis).")
w(f"# Each blade: {ELEMENTS} {NODES_PER_BEAM}-node Simo-Reissner beams from the attachment point to the tip, each in one section")
w("# (the spanwise coordinate is measured along the preconed blade from the shaft axis).")
w("# Not in the paper, from published BO105 data: radius 4.912 m, chord 0.27 m (Padfield, Helicopter Flight")
w("# Dynamics). The airfoil is a NACA 23012; no 23012 table is shipped (solvers/aero/strip/data/README.md: tables")
w("# are built only from published data), so the strip server uses the linear test table cl = 2 pi alpha, cd = 0")
w("# (no zero-lift angle, no drag, no stall): thrust and induced torque only.")
w("# Sections: the BO105's measured spanwise distributions were not available, so the shape of the table is")
w("# assumed (heavy stiff root fitting, soft blade neck, uniform blade, tip weights) and its magnitudes are")
w("# scaled to the published rotating frequencies at 44.4 rad/s: first flap 1.12/rev, first lag 0.70/rev,")
w("# first torsion 3.8/rev, and Padfield's flap inertia I_beta = 231.7 kg m^2 per blade (Lock number 5.1).")
w("# tests/structure: structure_bo105_rotating_frequencies measures those frequencies on this model.")
w(f"# Aero: strip theory, uniform momentum inflow, Prandtl tip and root loss (aerodynamic root at {g(ROOT_CUTOUT)} R,")
w(f"# an estimate), collective {g(math.degrees(COLLECTIVE))} deg at 0.75 R (about the 1-g hover thrust of a 2,300 kg BO105),")
w("# quasi-steady without the apparent-mass loads: with them the explicit serial coupling diverged within")
w("# 15 steps (they depend on the blade acceleration, handed over one step late).")
w("# The blades' lag mode (0.7/rev, no lag damper and no drag in this table) is barely damped: the shaft")
w("# torque and the in-plane tip motion ring at it after the start.")
w("# Torsion damping: the sections' centre of mass, the beam axis and the stations' reference points all")
w("# lie on the quarter chord and the linear table has cm = 0, so with omit_apparent_mass alone the rotor")
w("# had no aerodynamic pitch damping and its first torsion mode (3.75/rev) grew about 15% a revolution in")
w("# coupled runs (steady without air). strip_aero.keep_pitch_damping keeps the velocity-dependent")
w("# non-circulatory moment -pi rho b^3 U q / 2 (q the pitch rate; no acceleration term): with it the mode")
w("# decays (diagnosis: thrust peak-to-peak 1.1 kN in the third revolution, 0.5 kN in the sixth, the rest")
w("# the 0.7/rev lag mode). A centre of mass 3 cm ahead also decays it; 3 cm aft flutters violently.")
w(f"# Time step: one degree of azimuth ({g(DT)} s). Reference frames carry the collective ({g(math.degrees(REFERENCE_PITCH))} deg")
w("# here); the pitch drivers prescribe the pitch relative to it.")
w("# Solver: modified Newton with the kept matrix turned node by node (corotate_nodes) and the extrapolated")
w("# predictor in the hub's frame (2.3 instead of 3.1 iterations a step on bo105_hover, the same tolerances:")
w("# docs/PERFORMANCE.md, structure, session 6).")
if FREE_SHAFT:
    w("# VARIANT --free-shaft (cases/bo105_governor.case): the hub turns on a FREE revolute (hub and drive-train")
    w(f"# inertia {g(HUB_INERTIA)} kg m^2, an estimate) loaded by the shaft torque of the governor server through")
    w("# a joint force on the shaft's rotation (actuator gov.shaft_torque), against the aero torque. At")
    w(f"# t = {g(STEP_TIME)} s the collective steps by +{g(math.degrees(STEP))} deg over {g(STEP_DURATION * 1000)} ms; the governor holds the speed.")
    w(f"# Tuning: I = hub + 4 I_beta = {g(SHAFT_INERTIA)} kg m^2, D = 2 Q0/Omega = {g(D)} N m s/rad (Q0 = {g(Q0)} N m,")
    w(f"# the hover torque of bo105_hover.case), poles wn = {g(WN)} rad/s, zeta = {g(ZETA)}: Kp = 2 zeta wn I - D, Ki = I wn^2.")
    w("# The blades start from the steady-rotation equilibrium, found with the free shaft held at its start")
    w("# angle (adapters/structure/multibody_model.hpp, shaft_holds) and released for the run.")
    w('name: "bo105_governor"')
    w('description: "BO105-like hingeless rotor on a free shaft with a speed governor: +1 deg collective step."')
else:
    w("# The run starts from the steady-rotation equilibrium (centrifugal stiffening and coning) without aero;")
    w("# the first aero loads then set the blades flapping towards their loaded equilibrium.")
    if FORWARD:
        w(f"# VARIANT: forward flight at {g(round(V_FORWARD, 2))} m/s along +x (mu = {g(MU)}), shaft not tilted.")
    if AUTOPILOT:
        w("# --autopilot (cases/bo105_autopilot.case): the blade pitches come from the autopilot server (ap.pitch_1..4,")
        w("# deg), which trims thrust and the hub roll and pitch moments (the shaft joint's reaction moment, x and y)")
        w(f"# from a cold start at zero pitch (the reference frames carry no collective) to T = {g(AP_TARGET_THRUST)} N")
        w("# (the 1-g hover thrust of a 2,300 kg BO105) and zero moments; J measured by --fixed runs (see the")
        w(f"# generator). Gains {g(AP_GAIN)} 1/s per channel: 15 revolutions are 2.1 s, so e^-(3 x 2.1) = 0.2% of the")
        w("# cold-start error remains, and 3 1/s is well below the flap mode's damping (Lock number / 16 x Omega,")
        w("# about 14 1/s), so the rotor follows the pitch quasi-statically.")
        w('name: "bo105_autopilot"')
        w('description: "BO105-like hingeless rotor at mu = 0.1 trimmed by the autopilot from a cold start."')
    elif IBC is not None:
        w(f"# --ibc=AMP,PHASE (cases/bo105_ibc.case): {g(math.degrees(COLLECTIVE))} deg collective and no cyclic (untrimmed: the")
        w("# hingeless rotor carries the hub moment); the open-loop ibc server adds A cos(4 psi_b - phase) to every blade.")
        w('name: "bo105_ibc"')
        w(f'description: "BO105-like hingeless rotor at mu = {g(MU)} with a 4/rev collective IBC input."')
    elif FIXED is not None:
        w("# --fixed=T0,T1C,T1S: that collective and cyclic prescribed, to measure the autopilot's J.")
        w('name: "bo105_fixed"')
        w(f'description: "BO105-like hingeless rotor at mu = {g(MU)} with a prescribed collective and cyclic."')
    else:
        w('name: "bo105_hover"')
        w('description: "BO105-like hingeless four-blade rotor in hover: elastic blades, pitch bearings, strip theory."')
w(f"time {{ start: 0 end: {g(REVOLUTIONS * 2 * math.pi / OMEGA)} dt: {g(DT)} }}  # {g(REVOLUTIONS)} revolutions")
w("coupling { scheme: SERIAL step_deadline: 20 }")
surfaces = [f"blade{k + 1}" for k in range(BLADES)]
out += multibody_header(surfaces)
for k in range(BLADES):
    psi = 2 * math.pi * k / BLADES
    e1, _ = blade_frame(psi, REFERENCE_PITCH)
    root = (OFFSET * math.cos(psi), OFFSET * math.sin(psi), 0.0)
    for i in range(nodes_per_blade):
        r = node_radius(i)
        s = r - OFFSET  # along the preconed blade
        f1, f2 = blade_frame(psi, REFERENCE_PITCH + twist(r))
        p = [root[j] + s * e1[j] for j in range(3)]
        w(f'    nodes {{ name: "b{k}_{i}" {vec("position", p)} {frame(f1, f2)} }}')
for k, (r_end, m, eif, eil, gj, ip) in enumerate(SECTION_TABLE):
    r_start = OFFSET if k == 0 else SECTION_TABLE[k - 1][0]
    # i22 (about the chordwise axis 2) a tenth of the polar inertia, i33 the rest (a thin section).
    w(f'    sections {{ name: "s{k + 1}" ea: {g(EA)} ga2: {g(GA)} ga3: {g(GA)} gj: {g(gj)} ei2: {g(eif)} ei3: {g(eil)} '
      f'mass_per_length: {g(m)} i22: {g(0.1 * ip)} i33: {g(0.9 * ip)} }}  # r = {g(r_start)}..{g(r_end)} m')
for k in range(BLADES):
    for e in range(ELEMENTS):
        first = e * (NODES_PER_BEAM - 1)
        mid = 0.5 * (ENDS[e] + ENDS[e + 1])
        names = ", ".join(f'"b{k}_{first + j}"' for j in range(NODES_PER_BEAM))
        w(f'    beams {{ name: "b{k}_e{e}" nodes: [{names}] section: "s{section_at(mid) + 1}" }}')
if FREE_SHAFT:
    w(f'    bodies {{ name: "hub_body" node: "hub" mass: 200 inertia_diagonal {{ x: 125 y: 125 z: {g(HUB_INERTIA)} }} }}')
    w('    joints { name: "shaft" type: REVOLUTE node_b: "hub" axis { z: 1 } }')
else:
    w(f'    joints {{ name: "shaft" type: REVOLUTE node_b: "hub" axis {{ z: 1 }} driver {{ function {{ rate: {g(OMEGA)} }} }} }}')
for k in range(BLADES):
    e1, _ = blade_frame(2 * math.pi * k / BLADES, REFERENCE_PITCH)
    if FREE_SHAFT:
        drive = f"function {{ step: {g(STEP)} step_time: {g(STEP_TIME)} step_duration: {g(STEP_DURATION)} }}"
    elif AUTOPILOT or IBC is not None:  # absolute pitch in deg; the reference frames carry REFERENCE_PITCH
        drive = f'actuator: "{"ap" if AUTOPILOT else "ibc"}.pitch_{k + 1}" scale: {g(math.pi / 180)} offset: {g(-REFERENCE_PITCH)}'
    elif FIXED is not None:
        drive = fixed_pitch_drive(*(math.radians(v) for v in FIXED), 2 * math.pi * k / BLADES, OMEGA, REFERENCE_PITCH)
    else:
        drive = "function { value: 0 }"
    w(f'    joints {{ name: "pitch{k}" type: REVOLUTE node_a: "hub" node_b: "b{k}_0" {vec("axis", e1)} driver {{ {drive} }} }}')
if FREE_SHAFT:
    w('    joint_forces { joint: "shaft" coordinate: 0 actuator: "gov.shaft_torque" }')
w(f"    initial_rotation {{ axis {{ z: 1 }} speed: {g(OMEGA)} steady_equilibrium: true }}")
w('    solver { rho_inf: 0.6 modified_newton: true corotation_node: "hub" corotate_nodes: true extrapolated_predictor: true }')
strip = (RADIUS * (1 - ROOT_CUTOUT)) / STATIONS
for k in range(BLADES):
    psi = 2 * math.pi * k / BLADES
    e1, e2 = blade_frame(psi, REFERENCE_PITCH)
    nodes = ", ".join(f'"b{k}_{i}"' for i in range(nodes_per_blade))
    w(f'    markers {{ surface: "{surfaces[k]}" rotation {{ {vec("e1", e1)} {vec("e2", e2)} }} '
      f'{vec("translation", (OFFSET * math.cos(psi), OFFSET * math.sin(psi), 0.0))} nodes: [{nodes}] }}')
tip = f"b0_{nodes_per_blade - 1}"
w('    sensors { name: "azimuth" kind: JOINT_ANGLE target: "shaft" }')
w('    sensors { name: "shaft_rate" kind: JOINT_RATE target: "shaft" }')
w('    sensors { name: "shaft_torque" kind: JOINT_MOMENT target: "shaft" component: 2 }')
w('    sensors { name: "shaft_thrust" kind: JOINT_FORCE target: "shaft" component: 2 }')
w('    sensors { name: "hub_roll_moment" kind: JOINT_MOMENT target: "shaft" component: 0 }')
w('    sensors { name: "hub_pitch_moment" kind: JOINT_MOMENT target: "shaft" component: 1 }')
w('    sensors { name: "pitch_angle" kind: JOINT_COORDINATE target: "pitch0" coordinate: 0 }')
w('    sensors { name: "pitch_moment" kind: JOINT_DRIVE_FORCE target: "pitch0" coordinate: 0 }')
w(f'    sensors {{ name: "tip_flap" kind: NODE_POSITION target: "{tip}" component: 2 frame_node: "hub" }}')
w(f'    sensors {{ name: "tip_lag" kind: NODE_POSITION target: "{tip}" component: 1 frame_node: "hub" }}')
w('    sensors { name: "root_flap_moment" kind: BEAM_MOMENT target: "b0_e0" component: 1 }')
w('    sensors { name: "root_lag_moment" kind: BEAM_MOMENT target: "b0_e0" component: 2 }')
w("  }")
w("}")
if FREE_SHAFT:
    out += governor_participant(OMEGA, KP, KI, Q0)
# The apparent-mass loads depend on the blade's acceleration, which the explicit serial coupling hands
# to the aero one step late: with them this case diverged within 15 steps (thrust x20, then Newton
# failed). They are small here (pi rho b^2 = 0.07 kg/m against 5.4 kg/m of blade), so they are left out
# until an implicit (iterated) coupling exists.
out += strip_participant(surfaces, RADIUS, BLADES, OMEGA, ["omit_apparent_mass: true", "keep_pitch_damping: true", "tip_loss: true",
                                                           f"root_cutout: {g(ROOT_CUTOUT)}"])
if AUTOPILOT:
    out += autopilot_participant(BLADES, AP_TARGET_THRUST, g(AP_GAIN), jacobian=AP_JACOBIAN)
if IBC is not None:
    out += ibc_participant(BLADES, math.degrees(COLLECTIVE), IBC[0], IBC[1])
w(flight(V_FORWARD if FORWARD else None))
# Stations in the surface frame (x along the preconed blade from the attachment point, y toward the
# leading edge): STATIONS equal strips from the aerodynamic root to the tip.
for s in surfaces:
    w("surfaces {")
    w(f'  name: "{s}"')
    for j in range(STATIONS):
        # Both edges from the index, so that a strip's start is exactly the previous one's end.
        a = ROOT_CUTOUT * RADIUS - OFFSET + j * strip
        b = ROOT_CUTOUT * RADIUS - OFFSET + (j + 1) * strip
        mid = 0.5 * (a + b)
        w(f"  stations {{ reference_point {{ x: {g(mid)} }} span_start: {g(a)} span_end: {g(b)} chord: {g(CHORD)} "
          f'twist_deg: {g(math.degrees(twist(OFFSET + mid)))} airfoil: "linear_2pi" }}')
    w("}")
print("\n".join(out))
