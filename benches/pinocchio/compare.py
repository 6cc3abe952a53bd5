"""Prints the ratio table of run.sh: Pinocchio ns per call over symdyn's, per robot and function."""
import json, sys

def load(path):
    return [json.loads(l) for l in open(path) if l.strip()]

# Each binary may have run several times (run.sh's RUNS): the minimum counts.
ours = {}
for r in load(sys.argv[1]):
    k = (r["robot"], r["fn"])
    ours[k] = min(ours.get(k, float("inf")), r["ns"])
pin = {}
# The code-generating peers' records say which peer they are (`"peer": "casadi"`).
peers = {}
for path in sys.argv[2:]:
    for r in load(path):
        k = (r["robot"], r["fn"])
        table = peers.setdefault(r["peer"], {}) if "peer" in r else pin
        table[k] = min(table.get(k, float("inf")), r["ns"])

pairs = [
    ("τ", "inverse_dynamics", "rnea"),
    ("M", "mass_matrix", "crba"),
    ("C", "coriolis_matrix", "computeCoriolisMatrix"),
    ("g", "gravity", "computeGeneralizedGravity"),
    ("Y", "regressor", "computeJointTorqueRegressor"),
    ("forward dynamics", "forward_dynamics", "aba"),
    ("all terms", "all_terms", "computeAllTerms"),
    ("∂τ (RNEA derivatives)", "inverse_dynamics_derivatives", "computeRNEADerivatives"),
    ("∂q̈ (ABA derivatives)", "forward_dynamics_derivatives", "computeABADerivatives"),
    ("τ, x8 per state", "inverse_dynamics_x8", "rnea"),
    ("M, x8 per state", "mass_matrix_x8", "crba"),
    ("g, x8 per state", "gravity_x8", "computeGeneralizedGravity"),
    ("Y, x8 per state", "regressor_x8", "computeJointTorqueRegressor"),
    ("forward dynamics, x8 per state", "forward_dynamics_x8", "aba"),
    ("centroidal momentum matrix", "centroidal_momentum_matrix", "ccrba"),
]
robots = ["planar_2r", "ur5", "panda", "solo12", "g1"]
baked = [
    ("τ", "inverse_dynamics"),
    ("M", "mass_matrix"),
    ("g", "gravity"),
    ("forward dynamics", "forward_dynamics"),
]
print("| function | " + " | ".join(f"{r}: symdyn ns / Pinocchio ns (ratio)" for r in robots) + " |")
print("|---" * (len(robots) + 1) + "|")
for label, ours_fn, pin_fn in pairs:
    cells = []
    for r in robots:
        a, b = ours.get((r, ours_fn)), pin.get((r, pin_fn))
        cells.append(f"{a:.0f} / {b:.0f} ({b / a:.1f}×)" if a and b else "–")
    print(f"| {label} | " + " | ".join(cells) + " |")

print()
print("θ baked in as constants (`*_nominal`), against θ as an argument, symdyn ns:")
print("| function | " + " | ".join(robots) + " |")
print("|---" * (len(robots) + 1) + "|")
for label, fn in baked:
    cells = []
    for r in robots:
        a, b = ours.get((r, fn + "_nominal")), ours.get((r, fn))
        cells.append(f"{a:.0f} vs {b:.0f} ({b / a:.2f}×)" if a and b else "–")
    print(f"| {label} | " + " | ".join(cells) + " |")

# Against the code generators: CasADi's SX code generation (casadi-kin-dyn, C by casadi 3.8
# with `cse`, gcc -O3 -march=native; its forward dynamics is the faster of its ABA and of a
# symbolic LDLᵀ of M) and Pinocchio's CppADCodeGen backend (gcc -Ofast).
def lead(x):
    """A lead over the peers, bold when below the 2× target, as the docs' tables mark misses."""
    return f"{x:.2f}×" if round(x, 2) >= 2.0 else f"**{x:.2f}×**"


if peers:
    casadi, cg = peers.get("casadi", {}), peers.get("pinocchio-cg", {})
    print()
    print("Against the code generators, ns per call: symdyn / CasADi / Pinocchio-CG, and symdyn's")
    print("lead over the fastest of them:")
    print("| function | " + " | ".join(robots) + " |")
    print("|---" * (len(robots) + 1) + "|")
    for label, fn, theirs in [
        ("τ", "inverse_dynamics", ["inverse_dynamics"]),
        ("M", "mass_matrix", ["mass_matrix"]),
        ("g", "gravity", ["gravity"]),
        ("forward dynamics", "forward_dynamics", ["forward_dynamics", "forward_dynamics_ldl"]),
        ("∂τ", "inverse_dynamics_derivatives", ["inverse_dynamics_derivatives"]),
        ("∂q̈", "forward_dynamics_derivatives", ["forward_dynamics_derivatives"]),
    ]:
        cells = []
        for r in robots:
            a = ours.get((r, fn))
            c = [(casadi[(r, t)], t) for t in theirs if (r, t) in casadi]
            c = min(c) if c else None
            g = cg.get((r, fn))
            times = [x for x in (c[0] if c else None, g) if x]
            if not a or not times:
                cells.append("–")
                continue
            ctext = "–" if not c else f"{c[0]:.0f}" + (" (LDLᵀ)" if c[1].endswith("_ldl") else "")
            gtext = "–" if not g else f"{g:.0f}"
            cells.append(f"{a:.0f} / {ctext} / {gtext} ({lead(min(times) / a)})")
        print(f"| {label} | " + " | ".join(cells) + " |")

    # Like for like: the peers' generated code has the URDF's inertias as constants, as
    # symdyn's `*_nominal` forms have them.
    print()
    print("θ baked in on both sides (symdyn's `*_nominal`; the peers' constants are the same URDF's")
    print("inertias): symdyn ns / the fastest peer's ns, and symdyn's lead:")
    print("| function | " + " | ".join(robots) + " |")
    print("|---" * (len(robots) + 1) + "|")
    for label, fn in baked:
        cells = []
        for r in robots:
            a = ours.get((r, fn + "_nominal"))
            theirs = [casadi.get((r, fn)), casadi.get((r, fn + "_ldl")), cg.get((r, fn))]
            theirs = [x for x in theirs if x]
            cells.append(f"{a:.0f} / {min(theirs):.0f} ({lead(min(theirs) / a)})"
                         if a and theirs else "–")
        print(f"| {label} | " + " | ".join(cells) + " |")
