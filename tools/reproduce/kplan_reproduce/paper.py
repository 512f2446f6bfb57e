"""The paper's numbers and the experiment's fixed parameters.

Stefansson & Johansson, "Computing Complexity-aware Plans Using Kolmogorov
Complexity", CDC 2021, Section V.
"""

# Tables I-III: (first rank, last rank, execution complexity).
PAPER_TABLES = {
    10: [(1, 4, 47.30), (5, 8, 47.79), (9, 12, 47.91), (13, 16, 47.92),
         (17, 24, 48.30), (25, 30, 48.36)],
    20: [(1, 4, 36.49), (5, 8, 38.39), (9, 12, 38.79), (13, 16, 38.39),
         (17, 20, 38.60), (21, 28, 62.57), (29, 30, 39.75)],
    60: [(1, 4, 58.80), (5, 8, 59.96), (9, 16, 60.53), (17, 20, 60.88),
         (21, 28, 61.20), (29, 30, 61.64)],
}
PAPER_TIME = {10: "21 s", 20: "16 min", 60: "15 min"}
ROOM_NAME = {10: "small", 20: "medium", 60: "large"}
TABLE_OF_ROOM = {10: "I", 20: "II", 60: "III"}

ROOMS = (10, 20, 60)
QUICK_ROOMS = (10,)
K_SEQUENCES = 30
ESTIMATOR = ["--partition", "recursive", "--block", "12", "--min_length", "2"]
COPS_MAX_NODES = 50_000_000
STAGE = 12
SETUPS = [
    # key, preset, start A, start B, title
    ("corner", "eval2-corner", (12, 12), (40, 40),
     "Setup 1: s* in the corner"),
    ("center", "eval2-center", (30, 36), (47, 9),
     "Setup 2: s* in the middle"),
]
WHY_STARTS = {
    "corner": "A is 48 = 4l cells from s* in both coordinates; B is closer, "
              "but 20 cells, not a multiple of l, in both",
    "center": "A is on the vertical line through s*, 6 cells below it; B is "
              "on neither line through s* and no multiple of l away",
}
SOFT_BETAS = ["0.1", "1", "5"]
SWEEP_BETAS = ["%.4g" % (0.01 * 2 ** (i / 2)) for i in range(21)]
CLASS_CHUNK = 10000

# Table settings, in order of preference: key, table name, actions, label.
SETTINGS = [
    ("b5", "kplan-b5-d12", 5, "project's 5-symbol table `kplan-b5-d12`, "
                              "5 actions (the paper's setting)"),
    ("pub4", "ctm-b4-d12", 4, "published 4-symbol table `ctm-b4-d12`, "
                              "4 actions"),
    ("own4", "kplan-b4-d12", 4, "project's 4-symbol table `kplan-b4-d12`, "
                                "4 actions"),
]
SCAP_KEYS = ("b5", "pub4")
