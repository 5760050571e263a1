"""GENERATED from the declaration of the model 'compliant' (its ModelSpec) by
rimless.hybrid.contract. Do not edit: change the declaration and run
``python -m rimless.hybrid.contract rimless.models.compliant.model:SPEC``.

The positions of the model's events (``EV_*``, as its kernels' ``event(mode, i,
...)`` numbers them), records (``R_*``, the columns ``step_end`` writes), runtime
parameters (``P_*``, the slots of ``params.vector()``) and accumulators (``A_*``).
"""

# events (ModelSpec.events)
EV_HEEL_STRIKE = 0  # STEP
EV_FELL_BACK = 1  # FAIL
EV_SCUFF = 2  # FAIL
EV_TH1_ZERO = 3  # MARKER
EV_ANKLE_RATE = 4  # MARKER
EV_PE_RATE = 5  # MARKER
EV_LIFT_OFF = 6  # FAIL
EV_KINK_0 = 7  # RESTART
EV_KINK_PI = 8  # RESTART
EV_LIFT_OFF_FLIGHT = 9  # RESTART
EV_IMPACT_PULLS = 10  # FAIL
EV_TOUCHDOWN = 11  # RESTART
EV_SLIP = 12  # RESTART
EV_STICK = 13  # RESTART
EV_SINGULAR = 14  # FAIL
EV_PAINLEVE = 15  # FAIL
EV_SETTLE = 16  # RESTART
EV_TRAILING_RELEASE = 17  # RESTART
EV_TRAILING_TOUCHDOWN = 18  # RESTART
EV_IN_GROUND = 19  # FAIL
EV_KINK_RELEASE_LO = 20  # RESTART
EV_KINK_RELEASE_HI = 21  # RESTART
N_EVENTS = 22

# the state (ModelSpec.state_names)
Y_X = 0
Y_Z = 1
Y_TH1 = 2
Y_TH2 = 3
Y_XDOT = 4
Y_ZDOT = 5
Y_TH1DOT = 6
Y_TH2DOT = 7

# records (ModelSpec.records)
R_R_MIN = 0  # [m]
R_R_MAX = 1  # [m]
R_TH_MIN = 2  # [rad]
R_TH_MAX = 3  # [rad]
R_OFF_LINEAR = 4  # [1]
R_NORMAL_FORCE_MIN = 5  # [N]
R_FRICTION_RATIO_MAX = 6  # [1]
R_T1 = 7  # [s]
R_T2 = 8  # [s]
R_T2_BOUNDARY = 9  # [1]
R_T_PE_PEAK = 10  # [s]
R_IMPACT_LOSS = 11  # [J]
R_KINKS = 12  # [1]
R_KINK_LOSS = 13  # [J]
R_CONSTRAINT_GAP_MAX = 14  # [m]
R_CONSTRAINT_VELOCITY_MAX = 15  # [m/s]
R_STANCE_ENERGY_CHANGE = 16  # [J]
R_FLIGHT_TIME = 17  # [s]
R_TOUCHDOWNS = 18  # [1]
R_HEEL_STRIKE_IN_FLIGHT = 19  # [1]
R_SLIP_DISTANCE = 20  # [m]
R_FRICTION_WORK = 21  # [J]
R_TOUCHDOWN_LOSS = 22  # [J]
R_DAMPING_LOSS = 23  # [J]
R_SLIP_VELOCITY_PLUS = 24  # [m/s]
R_TRAILING_CONTACT_TIME = 25  # [s]
R_TRAILING_PENETRATION = 26  # [m]
R_TRAILING_TOUCHDOWNS = 27  # [1]
R_KINK_HOLD_TIME = 28  # [s]
N_REC = 29

# parameters (ModelSpec.parameters)
P_M = 0
P_MF = 1
P_S = 2
P_IW = 3
P_IF = 4
P_L = 5
P_GX = 6
P_GZ = 7
P_R1 = 8
P_R2 = 9
P_RD = 10
P_K = 11
P_C = 12
P_ALPHA = 13
P_B = 14
P_THD = 15
P_LEGS = 16
P_LOCKED = 17
P_POST = 18
P_RIGID = 19
P_UNILATERAL = 20
P_KINKS = 21
P_BAUMGARTE = 22
P_BETA = 23
P_CA = 24
P_SA = 25
P_FLIGHT = 26
P_MU = 27
P_TRAILING = 28
P_CAD = 29
P_SAD = 30
P_CTD = 31
P_STD = 32
N_P = 33

# accumulators (ModelSpec.accumulators)
A_RMIN = 0
A_RMAX = 1
A_THMIN = 2
A_THMAX = 3
A_NMIN = 4
A_FRIC = 5
A_GAP = 6
A_VEL = 7
A_VELR = 8
A_E_START = 9
A_E_REF = 10
A_NKINK = 11
A_KLOSS = 12
A_T1 = 13
A_BEST_R = 14
A_BEST_R_T = 15
A_BEST_R_IDX = 16
A_BEST_V = 17
A_BEST_V_T = 18
A_LOSS = 19
A_TLIFT = 20
A_FLIGHT = 21
A_NTOUCH = 22
A_HSF = 23
A_SLIP = 24
A_FWORK = 25
A_TDLOSS = 26
A_DAMP = 27
A_TPREV = 28
A_PDAMP = 29
A_PSLIP = 30
A_PFRIC = 31
A_VPLUS = 32
A_TCT = 33
A_TC0 = 34
A_TPEN = 35
A_TTD = 36
A_T0 = 37
A_ETD = 38
A_KST = 39
A_KS0 = 40
N_ACC = 41

__all__ = [
    "EV_HEEL_STRIKE",
    "EV_FELL_BACK",
    "EV_SCUFF",
    "EV_TH1_ZERO",
    "EV_ANKLE_RATE",
    "EV_PE_RATE",
    "EV_LIFT_OFF",
    "EV_KINK_0",
    "EV_KINK_PI",
    "EV_LIFT_OFF_FLIGHT",
    "EV_IMPACT_PULLS",
    "EV_TOUCHDOWN",
    "EV_SLIP",
    "EV_STICK",
    "EV_SINGULAR",
    "EV_PAINLEVE",
    "EV_SETTLE",
    "EV_TRAILING_RELEASE",
    "EV_TRAILING_TOUCHDOWN",
    "EV_IN_GROUND",
    "EV_KINK_RELEASE_LO",
    "EV_KINK_RELEASE_HI",
    "N_EVENTS",
    "Y_X",
    "Y_Z",
    "Y_TH1",
    "Y_TH2",
    "Y_XDOT",
    "Y_ZDOT",
    "Y_TH1DOT",
    "Y_TH2DOT",
    "R_R_MIN",
    "R_R_MAX",
    "R_TH_MIN",
    "R_TH_MAX",
    "R_OFF_LINEAR",
    "R_NORMAL_FORCE_MIN",
    "R_FRICTION_RATIO_MAX",
    "R_T1",
    "R_T2",
    "R_T2_BOUNDARY",
    "R_T_PE_PEAK",
    "R_IMPACT_LOSS",
    "R_KINKS",
    "R_KINK_LOSS",
    "R_CONSTRAINT_GAP_MAX",
    "R_CONSTRAINT_VELOCITY_MAX",
    "R_STANCE_ENERGY_CHANGE",
    "R_FLIGHT_TIME",
    "R_TOUCHDOWNS",
    "R_HEEL_STRIKE_IN_FLIGHT",
    "R_SLIP_DISTANCE",
    "R_FRICTION_WORK",
    "R_TOUCHDOWN_LOSS",
    "R_DAMPING_LOSS",
    "R_SLIP_VELOCITY_PLUS",
    "R_TRAILING_CONTACT_TIME",
    "R_TRAILING_PENETRATION",
    "R_TRAILING_TOUCHDOWNS",
    "R_KINK_HOLD_TIME",
    "N_REC",
    "P_M",
    "P_MF",
    "P_S",
    "P_IW",
    "P_IF",
    "P_L",
    "P_GX",
    "P_GZ",
    "P_R1",
    "P_R2",
    "P_RD",
    "P_K",
    "P_C",
    "P_ALPHA",
    "P_B",
    "P_THD",
    "P_LEGS",
    "P_LOCKED",
    "P_POST",
    "P_RIGID",
    "P_UNILATERAL",
    "P_KINKS",
    "P_BAUMGARTE",
    "P_BETA",
    "P_CA",
    "P_SA",
    "P_FLIGHT",
    "P_MU",
    "P_TRAILING",
    "P_CAD",
    "P_SAD",
    "P_CTD",
    "P_STD",
    "N_P",
    "A_RMIN",
    "A_RMAX",
    "A_THMIN",
    "A_THMAX",
    "A_NMIN",
    "A_FRIC",
    "A_GAP",
    "A_VEL",
    "A_VELR",
    "A_E_START",
    "A_E_REF",
    "A_NKINK",
    "A_KLOSS",
    "A_T1",
    "A_BEST_R",
    "A_BEST_R_T",
    "A_BEST_R_IDX",
    "A_BEST_V",
    "A_BEST_V_T",
    "A_LOSS",
    "A_TLIFT",
    "A_FLIGHT",
    "A_NTOUCH",
    "A_HSF",
    "A_SLIP",
    "A_FWORK",
    "A_TDLOSS",
    "A_DAMP",
    "A_TPREV",
    "A_PDAMP",
    "A_PSLIP",
    "A_PFRIC",
    "A_VPLUS",
    "A_TCT",
    "A_TC0",
    "A_TPEN",
    "A_TTD",
    "A_T0",
    "A_ETD",
    "A_KST",
    "A_KS0",
    "N_ACC",
]
